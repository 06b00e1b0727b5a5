#pragma once

// Checks on a value already of the right type. Each returns nothing when the
// value is fine, or the reason it is not, worded for the technician.

#include <functional>
#include <initializer_list>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "wording.hpp"

namespace horizon::config {

template <class T>
using Check = std::function<std::optional<std::string>(const T&)>;

using Problem = std::optional<std::string>;

inline auto above(double low) {
  return [low](auto value) -> Problem {
    if (value > low)
      return std::nullopt;
    return "must be greater than " + format_number(low) + ", got " + format_number(value);
  };
}

inline auto at_least(double low) {
  return [low](auto value) -> Problem {
    if (value >= low)
      return std::nullopt;
    return "must be at least " + format_number(low) + ", got " + format_number(value);
  };
}

// Inclusive at both ends.
inline auto between(double low, double high) {
  return [low, high](auto value) -> Problem {
    if (value >= low && value <= high)
      return std::nullopt;
    return "must be between " + format_number(low) + " and " + format_number(high) + ", got " +
           format_number(value);
  };
}

// Exclusive at both ends.
inline auto strictly_between(double low, double high) {
  return [low, high](auto value) -> Problem {
    if (value > low && value < high)
      return std::nullopt;
    return "must be greater than " + format_number(low) + " and less than " + format_number(high) +
           ", got " + format_number(value);
  };
}

// low <= value < high.
inline auto at_least_and_below(double low, double high) {
  return [low, high](auto value) -> Problem {
    if (value >= low && value < high)
      return std::nullopt;
    return "must be at least " + format_number(low) + " and less than " + format_number(high) +
           ", got " + format_number(value);
  };
}

inline auto one_of_numbers(std::vector<int> allowed) {
  return [allowed](int value) -> Problem {
    for (int candidate : allowed) {
      if (candidate == value)
        return std::nullopt;
    }
    std::vector<std::string> names;
    for (int candidate : allowed)
      names.push_back(std::to_string(candidate));
    std::vector<std::string_view> views(names.begin(), names.end());
    return "must be " + join_alternatives(views) + ", got " + std::to_string(value);
  };
}

// `what` names the kind of value in the message: unknown backend "usb" (...).
inline auto one_of(std::span<const std::string_view> allowed, std::string what) {
  return [allowed, what](const std::string& value) -> Problem {
    for (std::string_view candidate : allowed) {
      if (candidate == value)
        return std::nullopt;
    }
    return "unknown " + what + " " + in_quotes(value) + " (expected " + join_alternatives(allowed) +
           ")";
  };
}

// GPIO chips have well under 512 lines. Larger numbers are the global sysfs
// numbers of old tutorials (a Raspberry Pi's GPIO 5 is sysfs 517 on recent
// kernels), which libgpiod does not use.
inline constexpr unsigned kMaxGpioOffset = 511;

inline auto gpio_offset() {
  return [](unsigned line) -> Problem {
    if (line <= kMaxGpioOffset)
      return std::nullopt;
    return "line " + std::to_string(line) +
           " looks like a global sysfs GPIO number: give the line's offset on its chip, as "
           "gpioinfo lists it (below 512)";
  };
}

inline auto non_empty() {
  return [](const std::string& value) -> Problem {
    if (!value.empty())
      return std::nullopt;
    return std::string("must not be empty");
  };
}

}  // namespace horizon::config
