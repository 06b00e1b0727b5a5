#include "press_detector.hpp"

namespace horizon::drivers::gpio_detail {

bool PressDetector::update(bool pressed, TimePoint now) {
  if (!level_ || *level_ != pressed) {
    level_ = pressed;
    since_ = now;
  }
  const bool stable = now - since_ >= debounce_;
  if (!pressed) {
    released_ = released_ || stable;
    return false;
  }
  return released_ && stable;
}

}  // namespace horizon::drivers::gpio_detail
