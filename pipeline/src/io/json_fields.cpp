#include "json_fields.hpp"

#include <cmath>
#include <limits>
#include <utility>

#include "folder_paths.hpp"
#include "horizon/json/bounded_parse.hpp"
#include "horizon/pipeline/io/sha256.hpp"

namespace horizon::pipeline::io_detail {

JsonFields::JsonFields(std::string file, std::vector<FormatProblem>& problems)
    : file_(std::move(file)), problems_(problems) {}

void JsonFields::problem(const std::string& path, const std::string& message,
                         FormatProblem::Kind kind) {
  problems_.push_back({file_, path.empty() ? message : path + ": " + message, kind});
}

std::optional<Node> JsonFields::member(const Node& parent, const std::string& key, Need need) {
  const std::string path = member_path(parent.path, key);
  const auto found = parent.value->find(key);
  if (found == parent.value->end()) {
    if (need == Need::Required)
      problem(path, "required key is missing");
    return std::nullopt;
  }
  return Node{&*found, path};
}

namespace {

bool expect(JsonFields& fields, const Node& node, bool ok, const std::string& expected) {
  if (!ok)
    fields.problem(node.path, "expected " + expected + ", got " + type_name(*node.value));
  return ok;
}

}  // namespace

std::optional<Node> JsonFields::object(const Node& parent, const std::string& key, Need need) {
  auto node = member(parent, key, need);
  if (node && !expect(*this, *node, node->value->is_object(), "an object"))
    return std::nullopt;
  return node;
}

std::optional<Node> JsonFields::array(const Node& parent, const std::string& key, Need need) {
  auto node = member(parent, key, need);
  if (node && !expect(*this, *node, node->value->is_array(), "an array"))
    return std::nullopt;
  return node;
}

std::optional<std::string> JsonFields::string(const Node& parent, const std::string& key,
                                              Need need) {
  auto node = member(parent, key, need);
  if (!node || !expect(*this, *node, node->value->is_string(), "a string"))
    return std::nullopt;
  return node->value->get<std::string>();
}

std::optional<double> JsonFields::number(const Node& parent, const std::string& key, Need need) {
  auto node = member(parent, key, need);
  if (!node || !expect(*this, *node, node->value->is_number(), "a number"))
    return std::nullopt;
  return node->value->get<double>();
}

std::optional<double> JsonFields::positive(const Node& parent, const std::string& key, Need need) {
  auto value = number(parent, key, need);
  if (value && !(*value > 0)) {
    problem(member_path(parent.path, key), "must be greater than 0, got " + json(*value).dump());
    return std::nullopt;
  }
  return value;
}

std::optional<int> JsonFields::integer(const Node& parent, const std::string& key, Need need) {
  auto node = member(parent, key, need);
  if (!node || !expect(*this, *node, node->value->is_number_integer(), "an integer"))
    return std::nullopt;
  const double value = node->value->get<double>();
  if (value < std::numeric_limits<int>::min() || value > std::numeric_limits<int>::max()) {
    problem(node->path, "integer out of range: " + node->value->dump());
    return std::nullopt;
  }
  return node->value->get<int>();
}

std::optional<cv::Vec3d> JsonFields::vec3(const Node& parent, const std::string& key, Need need) {
  auto node = array(parent, key, need);
  if (!node)
    return std::nullopt;
  const json& values = *node->value;
  bool numbers = values.size() == 3;
  for (const auto& value : values)
    numbers = numbers && value.is_number();
  if (!numbers) {
    problem(node->path, "expected 3 numbers, got " + values.dump());
    return std::nullopt;
  }
  return cv::Vec3d(values[0].get<double>(), values[1].get<double>(), values[2].get<double>());
}

namespace {

bool is_3x3_numbers(const json& rows) {
  if (!rows.is_array() || rows.size() != 3)
    return false;
  for (const auto& row : rows) {
    if (!row.is_array() || row.size() != 3)
      return false;
    for (const auto& value : row) {
      if (!value.is_number())
        return false;
    }
  }
  return true;
}

// Singular relative to the size of the rows (Hadamard's bound), so the test
// does not depend on the units of the matrix.
bool is_singular(const cv::Matx33d& m) {
  double bound = 1.0;
  for (int row = 0; row < 3; ++row)
    bound *= cv::norm(m.row(row));
  return bound == 0.0 || std::abs(cv::determinant(m)) <= 1e-12 * bound;
}

}  // namespace

std::optional<cv::Matx33d> JsonFields::homography(const Node& parent, const std::string& key,
                                                  Need need) {
  auto node = member(parent, key, need);
  if (!node)
    return std::nullopt;
  if (!is_3x3_numbers(*node->value)) {
    problem(node->path, "expected a 3x3 matrix (3 rows of 3 numbers), got " + node->value->dump());
    return std::nullopt;
  }
  cv::Matx33d m;
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 3; ++col)
      m(row, col) = (*node->value)[row][col].get<double>();
  }
  if (is_singular(m)) {
    problem(node->path, "the matrix is singular (it cannot map pixels to millimetres)");
    return std::nullopt;
  }
  return m;
}

std::optional<std::string> JsonFields::folder_path(const Node& parent, const std::string& key,
                                                   Need need) {
  auto file = string(parent, key, need);
  if (!file)
    return std::nullopt;
  if (auto why = lexical_path_problem(*file)) {
    problem(member_path(parent.path, key), *why);
    return std::nullopt;
  }
  return file;
}

std::optional<std::string> JsonFields::sha256(const Node& parent, const std::string& key,
                                              Need need) {
  auto text = string(parent, key, need);
  if (text && !is_sha256_hex(*text)) {
    problem(member_path(parent.path, key),
            "expected 64 lower-case hex digits, got \"" + *text + "\"");
    return std::nullopt;
  }
  return text;
}

std::string member_path(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

std::string element_path(const std::string& parent, std::size_t index) {
  return parent + "[" + std::to_string(index) + "]";
}

std::string type_name(const json& value) {
  switch (value.type()) {
    case json::value_t::null:
      return "null";
    case json::value_t::object:
      return "an object";
    case json::value_t::array:
      return "an array";
    case json::value_t::string:
      return "a string";
    case json::value_t::boolean:
      return "a boolean";
    case json::value_t::number_float:
      return "a number (" + value.dump() + ")";
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
      return "an integer (" + value.dump() + ")";
    default:
      return "an unusable value";
  }
}

std::optional<json> parse_json_text(const std::string& text, const std::string& file,
                                    std::vector<FormatProblem>& problems) {
  bounded_json::Parsed<json> parsed = bounded_json::try_parse(text);
  if (!parsed.value)
    problems.push_back({file, parsed.failure.message()});
  return std::move(parsed.value);
}

json unknown_keys(const json& document, const json& modelled) {
  json extra = json::object();
  if (!document.is_object())
    return extra;
  for (const auto& [key, value] : document.items()) {
    const auto known = modelled.find(key);
    if (known == modelled.end()) {
      extra[key] = value;
    } else if (value.is_object() && known->is_object()) {
      json nested = unknown_keys(value, *known);
      if (!nested.empty())
        extra[key] = std::move(nested);
    }
  }
  return extra;
}

void merge_unknown_keys(json& modelled, const json& extra) {
  if (!extra.is_object() || !modelled.is_object())
    return;
  for (const auto& [key, value] : extra.items()) {
    const auto known = modelled.find(key);
    if (known == modelled.end())
      modelled[key] = value;
    else if (known->is_object())
      merge_unknown_keys(*known, value);
  }
}

json homography_to_json(const cv::Matx33d& homography) {
  json rows = json::array();
  for (int row = 0; row < 3; ++row)
    rows.push_back({homography(row, 0), homography(row, 1), homography(row, 2)});
  return rows;
}

std::string manifest_text(const json& document, const std::string& file,
                          std::vector<FormatProblem>& problems) {
  try {
    return document.dump(2) + "\n";
  } catch (const json::type_error& error) {
    problems.push_back({file, std::string("cannot be written: ") + error.what()});
    return "";
  }
}

}  // namespace horizon::pipeline::io_detail
