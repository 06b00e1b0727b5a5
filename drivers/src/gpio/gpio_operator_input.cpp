#include "horizon/drivers/gpio/gpio_operator_input.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <thread>

#include "gpio_lines.hpp"
#include "horizon/drivers/gpio_backends.hpp"
#include "horizon/drivers/hardware_fault.hpp"
#include "press_detector.hpp"

namespace horizon::drivers {

namespace {

class SteadyPollClock final : public PollClock {
 public:
  std::chrono::steady_clock::time_point now() override { return std::chrono::steady_clock::now(); }
  void sleep_for(std::chrono::milliseconds duration) override {
    std::this_thread::sleep_for(duration);
  }
};

constexpr std::size_t kContinueIndex = 0;
constexpr std::size_t kInterlockIndex = 1;

// Pulled toward the inactive level, so a broken wire or an unplugged pedal
// reads "released" and "door open", never "pressed" or "closed".
GpioBias resting_bias(bool active_low) {
  return active_low ? GpioBias::PullUp : GpioBias::PullDown;
}

GpioLineRequestConfig input_request(const config::GpioOperatorInput& config) {
  GpioLineRequestConfig request;
  request.consumer = gpio_detail::kConsumer;
  request.direction = GpioDirection::Input;
  request.offsets = {config.continue_line};
  request.active_low = {config.continue_active_low};
  request.bias = {resting_bias(config.continue_active_low)};
  if (config.interlock_line) {
    request.offsets.push_back(*config.interlock_line);
    request.active_low.push_back(config.interlock_active_low);
    request.bias.push_back(resting_bias(config.interlock_active_low));
  }
  return request;
}

std::string line_role(std::size_t index) {
  return index == kContinueIndex ? "the continue button" : "the door interlock";
}

std::string describe_input(const gpio_detail::OpenedChip& chip,
                           const config::GpioOperatorInput& config) {
  std::string text = "GPIO operator input on " + chip.info.name + " '" + chip.info.label +
                     "': continue on line " + std::to_string(config.continue_line);
  if (config.interlock_line) {
    text += ", interlock on line " + std::to_string(*config.interlock_line);
  }
  return text + ", debounce " + std::to_string(config.debounce_ms) + " ms";
}

}  // namespace

PollClock& steady_poll_clock() {
  static SteadyPollClock clock;
  return clock;
}

GpioOperatorInput::GpioOperatorInput(GpioChipPort& port, const config::GpioOperatorInput& config,
                                     PollClock& clock)
    : config_(config), clock_(clock) {
  gpio_detail::OpenedChip opened = gpio_detail::open_chip(port, config_.chip);
  chip_name_ = opened.info.name;
  description_ = describe_input(opened, config_);
  lines_read_ = "lines " + gpio_detail::join_offsets(input_request(config_).offsets);
  lines_ = gpio_detail::request_lines(opened, input_request(config_), line_role);
  chip_ = std::move(opened.chip);
}

GpioOperatorInput::~GpioOperatorInput() {
  try {
    lines_->release();
  } catch (const std::exception& error) {
    spdlog::error("could not release the GPIO operator input lines: {}", error.what());
  }
}

OperatorAnswer GpioOperatorInput::wait_for_continue(std::chrono::milliseconds timeout,
                                                    std::stop_token cancel) {
  gpio_detail::PressDetector press(std::chrono::milliseconds(config_.debounce_ms));
  const auto deadline = clock_.now() + timeout;
  while (!cancel.stop_requested()) {
    const auto now = clock_.now();
    if (press.update(read_lines("waiting for the continue button")[kContinueIndex], now)) {
      return OperatorAnswer::Continue;
    }
    if (now >= deadline) {
      return OperatorAnswer::TimedOut;
    }
    const auto left = std::chrono::ceil<std::chrono::milliseconds>(deadline - now);
    clock_.sleep_for(std::min(kPollInterval, left));
  }
  return OperatorAnswer::Cancelled;
}

std::optional<bool> GpioOperatorInput::interlock_closed() {
  if (!config_.interlock_line) {
    return std::nullopt;
  }
  return read_lines("reading the door interlock")[kInterlockIndex];
}

std::string GpioOperatorInput::describe() const {
  return description_;
}

std::vector<bool> GpioOperatorInput::read_lines(const char* purpose) {
  std::lock_guard lock(mutex_);
  try {
    return lines_->get_values();
  } catch (const std::system_error& error) {
    throw gpio_detail::line_fault(error, chip_name_,
                                  std::string(purpose) + " (" + lines_read_ + ")");
  }
}

std::unique_ptr<OperatorInput> open_gpio_operator_input(const config::GpioOperatorInput& config) {
  const std::unique_ptr<GpioChipPort> port = make_libgpiod_port();
  return std::make_unique<GpioOperatorInput>(*port, config);
}

}  // namespace horizon::drivers
