#include "json_text.hpp"

#include <algorithm>
#include <cctype>
#include <set>
#include <vector>

#include "horizon/json/bounded_parse.hpp"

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

bool is_blank(const std::string& text) {
  return std::all_of(text.begin(), text.end(), [](unsigned char c) { return std::isspace(c); });
}

}  // namespace

std::optional<Json> parse_json_text(const std::string& text, Issues& issues) {
  if (is_blank(text)) {
    issues.add("", "the file is empty (expected a JSON object)");
    return std::nullopt;
  }
  bounded_json::Parsed<Json> parsed = bounded_json::try_parse<Json>(text, {.allow_comments = true});
  if (!parsed.value) {
    issues.add("", parsed.failure.message());
    return std::nullopt;
  }
  // A second pass over text the bounded parse accepted, so never deeper than its limit.
  DuplicateKeyFinder finder(issues);
  Json::sax_parse(text, &finder, nlohmann::json::input_format_t::json, true, true);
  return std::move(parsed.value);
}

}  // namespace horizon::config
