#pragma once

// Reading JSON manifests without stopping at the first problem.

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "horizon/pipeline/io/format_error.hpp"

namespace horizon::pipeline::io_detail {

using nlohmann::json;

enum class Need { Required, Optional };

// A value in a document and its path for messages, e.g. "lamps[2].position_mm".
struct Node {
  const json* value;
  std::string path;
};

// Reads typed members out of a parsed document and records a problem, named
// by the member's path, for every missing or mistyped one, so one pass reports
// everything wrong with a file. Every getter returns nothing when the member
// is absent or unusable.
class JsonFields {
 public:
  JsonFields(std::string file, std::vector<FormatProblem>& problems);

  void problem(const std::string& path, const std::string& message,
               FormatProblem::Kind kind = FormatProblem::Kind::Malformed);

  std::optional<Node> member(const Node& parent, const std::string& key, Need need);
  std::optional<Node> object(const Node& parent, const std::string& key, Need need);
  std::optional<Node> array(const Node& parent, const std::string& key, Need need);
  std::optional<std::string> string(const Node& parent, const std::string& key, Need need);
  std::optional<double> number(const Node& parent, const std::string& key, Need need);
  std::optional<double> positive(const Node& parent, const std::string& key, Need need);
  std::optional<int> integer(const Node& parent, const std::string& key, Need need);
  std::optional<cv::Vec3d> vec3(const Node& parent, const std::string& key, Need need);
  // A 3x3 row-major matrix of numbers that is not singular.
  std::optional<cv::Matx33d> homography(const Node& parent, const std::string& key, Need need);
  // A relative path that stays inside the folder (lexically; symbolic links
  // are followed when the file is opened).
  std::optional<std::string> folder_path(const Node& parent, const std::string& key, Need need);
  std::optional<std::string> sha256(const Node& parent, const std::string& key, Need need);

 private:
  std::string file_;
  std::vector<FormatProblem>& problems_;
};

std::string member_path(const std::string& parent, const std::string& key);
std::string element_path(const std::string& parent, std::size_t index);
// "a string", "a number", ... for "expected X, got Y" messages.
std::string type_name(const json& value);

// Parses text as JSON (horizon/json's bounded parser: no deeper than its
// limit, no number beyond a double); when it is refused records why, with
// the line and column, against `file` and returns nothing.
std::optional<json> parse_json_text(const std::string& text, const std::string& file,
                                    std::vector<FormatProblem>& problems);

// The members of `document` that `modelled` (what the structs produce) lacks,
// at every depth of nested objects; arrays are left to their elements' own
// `extra`.
json unknown_keys(const json& document, const json& modelled);
// Adds those members back into freshly produced JSON; modelled values win.
void merge_unknown_keys(json& modelled, const json& extra);

json homography_to_json(const cv::Matx33d& homography);

// The text a writer puts in `file`: indented, keys sorted, so equal data gives
// equal bytes. Strings that are not UTF-8 cannot be written; that is recorded
// as a problem and the text is empty.
std::string manifest_text(const json& document, const std::string& file,
                          std::vector<FormatProblem>& problems);

}  // namespace horizon::pipeline::io_detail
