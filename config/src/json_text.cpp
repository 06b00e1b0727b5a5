#include "json_text.hpp"

#include <algorithm>
#include <cctype>
#include <set>
#include <vector>

namespace horizon::config {
namespace {

// Finds keys that appear twice in one object, tracking the path of every
// container on the way down so the issue can name where.
class DuplicateKeyFinder : public nlohmann::json_sax<Json> {
 public:
  explicit DuplicateKeyFinder(Issues& issues) : issues_(issues) {}

  bool null() override { return value(); }
  bool boolean(bool) override { return value(); }
  bool number_integer(number_integer_t) override { return value(); }
  bool number_unsigned(number_unsigned_t) override { return value(); }
  bool number_float(number_float_t, const string_t&) override { return value(); }
  bool string(string_t&) override { return value(); }
  bool binary(binary_t&) override { return value(); }
  bool start_object(std::size_t) override { return open(false); }
  bool start_array(std::size_t) override { return open(true); }
  bool end_object() override { return close(); }
  bool end_array() override { return close(); }
  bool key(string_t& name) override;
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) override {
    return false;
  }

 private:
  struct Container {
    bool is_array = false;
    std::string path;
    std::size_t next_index = 0;
    std::string current_key;
    std::set<std::string> keys;
  };

  std::string child_path();
  bool value() {
    child_path();
    return true;
  }
  bool open(bool is_array) {
    Container container;
    container.is_array = is_array;
    container.path = child_path();
    stack_.push_back(std::move(container));
    return true;
  }
  bool close() {
    stack_.pop_back();
    return true;
  }

  Issues& issues_;
  std::vector<Container> stack_;
};

// The path of the value starting now; advances the enclosing array's index.
std::string DuplicateKeyFinder::child_path() {
  if (stack_.empty())
    return "";
  Container& parent = stack_.back();
  if (parent.is_array)
    return index_path(parent.path, parent.next_index++);
  return key_path(parent.path, parent.current_key);
}

bool DuplicateKeyFinder::key(string_t& name) {
  Container& object = stack_.back();
  object.current_key = name;
  if (!object.keys.insert(name).second)
    issues_.add(key_path(object.path, name),
                "key given twice in one object (only the last value would be used)");
  return true;
}

// nlohmann reports a byte offset; people count lines and columns from 1.
std::string line_and_column(const std::string& text, std::size_t byte) {
  const std::size_t end = std::min(byte > 0 ? byte - 1 : 0, text.size());
  const auto newlines = std::count(text.begin(), text.begin() + static_cast<long>(end), '\n');
  const std::size_t line_start = text.rfind('\n', end == 0 ? 0 : end - 1);
  const std::size_t column =
      (line_start == std::string::npos || end == 0) ? end + 1 : end - line_start;
  return "line " + std::to_string(newlines + 1) + ", column " + std::to_string(column);
}

// Keeps nlohmann's reason ("syntax error while parsing ...") without its
// "[json.exception.parse_error.101] parse error at line 1, column 5: " prefix.
std::string reason_of(const nlohmann::json::parse_error& error) {
  const std::string what = error.what();
  const std::size_t column = what.find("column ");
  const std::size_t colon = what.find(": ", column == std::string::npos ? 0 : column);
  return colon == std::string::npos ? what : what.substr(colon + 2);
}

bool is_blank(const std::string& text) {
  return std::all_of(text.begin(), text.end(), [](unsigned char c) { return std::isspace(c); });
}

}  // namespace

std::optional<Json> parse_json_text(const std::string& text, Issues& issues) {
  if (is_blank(text)) {
    issues.add("", "the file is empty (expected a JSON object)");
    return std::nullopt;
  }
  Json root;
  try {
    root = Json::parse(text, nullptr, true, true);
  } catch (const nlohmann::json::parse_error& error) {
    issues.add("",
               "invalid JSON at " + line_and_column(text, error.byte) + ": " + reason_of(error));
    return std::nullopt;
  }
  DuplicateKeyFinder finder(issues);
  Json::sax_parse(text, &finder, nlohmann::json::input_format_t::json, true, true);
  return root;
}

}  // namespace horizon::config
