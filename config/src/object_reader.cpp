#include "object_reader.hpp"

#include <algorithm>

namespace horizon::config {

ObjectReader::ObjectReader(const Json& value, std::string path, Issues& issues)
    : object_(value.is_object() ? &value : nullptr), path_(std::move(path)), issues_(issues) {
  if (object_ == nullptr)
    issues_.add(path_, "expected an object, got " + describe_kind(value));
}

bool ObjectReader::has(std::string_view key) {
  return child(key) != nullptr;
}

const Json* ObjectReader::child(std::string_view key) {
  known_.emplace(key);
  if (object_ == nullptr)
    return nullptr;
  const auto found = object_->find(key);
  return found == object_->end() ? nullptr : &*found;
}

const Json* ObjectReader::required_child(std::string_view key) {
  const Json* value = child(key);
  // A non-object has already been reported; its keys are not missing one by one.
  if (value == nullptr && object_ != nullptr)
    issues_.add(path_of(key), "missing required key");
  return value;
}

void ObjectReader::reject_unknown_keys() {
  if (object_ == nullptr)
    return;
  for (const auto& [key, value] : object_->items()) {
    if (!known_.contains(key))
      issues_.add(path_of(key), "unknown key");
  }
}

namespace {

bool contains(std::span<const std::string_view> names, std::string_view name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

// Reports the blocks of backends other than the chosen one.
void reject_other_blocks(ObjectReader& in, std::span<const std::string_view> with_blocks,
                         const std::string& chosen) {
  for (std::string_view other : with_blocks) {
    if (other != chosen && in.has(other))
      in.issues().add(in.path_of(other), "this block is for the " + std::string(other) +
                                             " backend, but " + in.path_of("backend") + " is " +
                                             in_quotes(chosen));
  }
}

// With the backend unknown, which block is stale cannot be told: the blocks
// are taken as known, so they do not also show up as unknown keys.
BackendChoice ignore_blocks(ObjectReader& in, std::span<const std::string_view> with_blocks) {
  for (std::string_view name : with_blocks)
    in.child(name);
  return {};
}

}  // namespace

BackendChoice read_backend(ObjectReader& in, std::span<const std::string_view> backends,
                           std::span<const std::string_view> with_blocks,
                           std::string_view fallback) {
  BackendChoice choice;
  if (!fallback.empty() && !in.has("backend"))
    choice.name = fallback;
  else if (!in.required("backend", choice.name, one_of(backends, "backend")))
    return ignore_blocks(in, with_blocks);
  reject_other_blocks(in, with_blocks, choice.name);
  if (contains(with_blocks, choice.name)) {
    choice.block = in.child(choice.name);
    choice.block_path = in.path_of(choice.name);
  }
  return choice;
}

}  // namespace horizon::config
