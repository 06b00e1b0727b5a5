#pragma once

// Typed reads of JSON values that record an issue at the value's path instead
// of throwing, so that reading goes on and every problem is reported.

#include <cstdint>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "checks.hpp"
#include "issues.hpp"
#include "wording.hpp"

namespace horizon::config {

// Each converts `value` into `out`, or records "expected ..., got ..." and
// leaves `out` alone.
bool convert(const Json& value, const std::string& path, Issues& issues, bool& out);
bool convert(const Json& value, const std::string& path, Issues& issues, int& out);
bool convert(const Json& value, const std::string& path, Issues& issues, unsigned& out);
bool convert(const Json& value, const std::string& path, Issues& issues, std::uint64_t& out);
bool convert(const Json& value, const std::string& path, Issues& issues, double& out);
bool convert(const Json& value, const std::string& path, Issues& issues, std::string& out);

// Converts, then applies `check`; `out` changes only when both pass.
template <class T>
bool read_value(const Json& value, const std::string& path, Issues& issues, T& out,
                const std::type_identity_t<Check<T>>& check = {}) {
  T parsed{};
  if (!convert(value, path, issues, parsed))
    return false;
  if (check) {
    if (Problem problem = check(parsed)) {
      issues.add(path, std::move(*problem));
      return false;
    }
  }
  out = std::move(parsed);
  return true;
}

// An array whose elements each go through read_value; `out` gets the elements
// that read cleanly. Returns false if `value` is not an array or any element failed.
template <class T>
bool read_array(const Json& value, const std::string& path, Issues& issues, std::vector<T>& out,
                const std::type_identity_t<Check<T>>& check = {}) {
  if (!value.is_array()) {
    issues.add(path, "expected an array, got " + describe_kind(value));
    return false;
  }
  bool all_read = true;
  out.clear();
  for (std::size_t i = 0; i < value.size(); ++i) {
    T element{};
    all_read = read_value(value[i], index_path(path, i), issues, element, check) && all_read;
    out.push_back(std::move(element));
  }
  return all_read;
}

}  // namespace horizon::config
