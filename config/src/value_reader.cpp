#include "value_reader.hpp"

#include <cmath>
#include <limits>

namespace horizon::config {
namespace {

bool wrong_type(const Json& value, const std::string& path, Issues& issues,
                const std::string& expected) {
  issues.add(path, "expected " + expected + ", got " + describe_kind(value));
  return false;
}

// Whole numbers written as 200.0 are accepted where an integer is expected:
// they mean the same to the person who wrote them.
bool read_whole_number(const Json& value, const std::string& path, Issues& issues, double& out) {
  if (!value.is_number())
    return wrong_type(value, path, issues, "an integer");
  const double number = value.get<double>();
  if (std::trunc(number) != number) {
    issues.add(path, "expected an integer, got " + format_number(number));
    return false;
  }
  out = number;
  return true;
}

template <class Integer>
bool read_integer(const Json& value, const std::string& path, Issues& issues, Integer& out) {
  double number = 0;
  if (!read_whole_number(value, path, issues, number))
    return false;
  using Limits = std::numeric_limits<Integer>;
  const double low = static_cast<double>(Limits::min());
  // The first whole number too large, exactly: max() itself as a double
  // rounds up to 2^64 for 64 bits, and converting that back is undefined.
  const double too_large = std::ldexp(1.0, Limits::digits);
  if (number < low) {
    issues.add(path, "must be at least " + format_number(low) + ", got " + format_number(number));
    return false;
  }
  if (number >= too_large) {
    issues.add(path, "must be at most " + std::to_string(Limits::max()) + ", got " +
                         format_number(number));
    return false;
  }
  if (value.is_number_unsigned())
    out = static_cast<Integer>(value.get<std::uint64_t>());
  else if (value.is_number_integer())
    out = static_cast<Integer>(value.get<std::int64_t>());
  else
    out = static_cast<Integer>(number);
  return true;
}

}  // namespace

bool convert(const Json& value, const std::string& path, Issues& issues, bool& out) {
  if (!value.is_boolean())
    return wrong_type(value, path, issues, "true or false");
  out = value.get<bool>();
  return true;
}

bool convert(const Json& value, const std::string& path, Issues& issues, int& out) {
  return read_integer(value, path, issues, out);
}

bool convert(const Json& value, const std::string& path, Issues& issues, unsigned& out) {
  return read_integer(value, path, issues, out);
}

bool convert(const Json& value, const std::string& path, Issues& issues, std::uint64_t& out) {
  return read_integer(value, path, issues, out);
}

bool convert(const Json& value, const std::string& path, Issues& issues, double& out) {
  if (!value.is_number())
    return wrong_type(value, path, issues, "a number");
  out = value.get<double>();
  return true;
}

bool convert(const Json& value, const std::string& path, Issues& issues, std::string& out) {
  if (!value.is_string())
    return wrong_type(value, path, issues, "a string");
  out = value.get<std::string>();
  return true;
}

}  // namespace horizon::config
