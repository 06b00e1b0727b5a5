#pragma once

// Software debouncing of a push button sampled at irregular times.

#include <chrono>
#include <optional>

namespace horizon::drivers::gpio_detail {

class PressDetector {
 public:
  using TimePoint = std::chrono::steady_clock::time_point;

  explicit PressDetector(std::chrono::milliseconds debounce) : debounce_(debounce) {}

  // Feeds one sample (true: pressed). Returns true once a press has been
  // stable for the debounce time after a release stable as long; a press
  // already held at the first sample therefore needs a release first.
  bool update(bool pressed, TimePoint now);

 private:
  std::chrono::milliseconds debounce_;
  std::optional<bool> level_;  // the last sample
  TimePoint since_{};          // when the samples last changed level
  bool released_ = false;      // a stable release has been seen
};

}  // namespace horizon::drivers::gpio_detail
