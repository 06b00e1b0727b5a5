#pragma once

#include <set>
#include <span>
#include <string>
#include <string_view>

#include "value_reader.hpp"

namespace horizon::config {

// Reads the keys of one JSON object at a known path. Every key asked for is
// remembered, so reject_unknown_keys() can name the ones nobody reads: a
// misspelt key would otherwise be silently ignored and its default used.
class ObjectReader {
 public:
  // Records "expected an object" when `value` is not one; reads then find nothing.
  ObjectReader(const Json& value, std::string path, Issues& issues);

  const std::string& path() const { return path_; }
  std::string path_of(std::string_view key) const { return key_path(path_, key); }
  Issues& issues() const { return issues_; }

  bool has(std::string_view key);
  // The value of `key`, or nullptr when it is absent.
  const Json* child(std::string_view key);
  // The same, recording "missing required key" when it is absent.
  const Json* required_child(std::string_view key);

  // Keeps the default in `out` when the key is absent.
  template <class T>
  bool optional(std::string_view key, T& out, const std::type_identity_t<Check<T>>& check = {}) {
    const Json* value = child(key);
    return value != nullptr && read_value(*value, path_of(key), issues_, out, check);
  }

  template <class T>
  bool required(std::string_view key, T& out, const std::type_identity_t<Check<T>>& check = {}) {
    const Json* value = required_child(key);
    return value != nullptr && read_value(*value, path_of(key), issues_, out, check);
  }

  // Records "unknown key" for every key of the object that was never asked for.
  void reject_unknown_keys();

 private:
  const Json* object_;  // nullptr when the value is not an object
  std::string path_;
  Issues& issues_;
  std::set<std::string, std::less<>> known_;
};

// Reads "backend" (one of `backends`; `fallback` when absent, or a missing-key
// issue when there is no fallback) and returns the block keyed by that
// backend's name, or nullptr. A block of any other backend in `with_blocks` is
// reported: only the selected backend's settings may be present, so a
// half-edited file cannot leave stale settings that look active.
struct BackendChoice {
  std::string name;             // empty when missing or unknown
  const Json* block = nullptr;  // the selected backend's block, if present
  std::string block_path;       // its path, for messages
};
BackendChoice read_backend(ObjectReader& in, std::span<const std::string_view> backends,
                           std::span<const std::string_view> with_blocks,
                           std::string_view fallback = {});

}  // namespace horizon::config
