#include "horizon/drivers/gpio/gpio_relay_bank.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <stdexcept>

#include "gpio_lines.hpp"
#include "horizon/drivers/gpio_backends.hpp"
#include "horizon/drivers/hardware_fault.hpp"

namespace horizon::drivers {

namespace {

using gpio_detail::join_offsets;

void check_config(const config::GpioRelays& config) {
  if (config.lines.empty()) {
    throw std::invalid_argument("relays.gpio.lines: no lines given");
  }
  if (config.active_low.size() != config.lines.size()) {
    throw std::invalid_argument(
        "relays.gpio.active_low: " + std::to_string(config.active_low.size()) + " values for " +
        std::to_string(config.lines.size()) + " lines");
  }
}

GpioLineRequestConfig output_request(const config::GpioRelays& config) {
  GpioLineRequestConfig request;
  request.consumer = gpio_detail::kConsumer;
  request.direction = GpioDirection::Output;
  request.offsets = config.lines;
  request.active_low = config.active_low;
  request.initial_values.assign(config.lines.size(), false);
  // The relay board's own resistors set its rest state (docs/hardware.md).
  request.bias.assign(config.lines.size(), GpioBias::AsIs);
  return request;
}

std::string polarity(const std::vector<bool>& active_low) {
  const auto lows = std::count(active_low.begin(), active_low.end(), true);
  if (lows == 0) {
    return "active-high";
  }
  return lows == static_cast<long>(active_low.size()) ? "active-low" : "mixed polarity";
}

}  // namespace

GpioRelayBank::GpioRelayBank(GpioChipPort& port, const config::GpioRelays& config)
    : config_(config), state_(config.lines.size(), false) {
  check_config(config_);
  gpio_detail::OpenedChip opened = gpio_detail::open_chip(port, config_.chip);
  chip_name_ = opened.info.name;
  description_ = "GPIO relays on " + opened.info.name + " '" + opened.info.label + "', lines " +
                 join_offsets(config_.lines) + " (" + std::to_string(config_.lines.size()) +
                 " channels, " + polarity(config_.active_low) + ")";
  lines_ = gpio_detail::request_lines(opened, output_request(config_), [](std::size_t channel) {
    return "relay channel " + std::to_string(channel);
  });
  chip_ = std::move(opened.chip);
}

GpioRelayBank::~GpioRelayBank() {
  // Switching off first: after release the kernel may leave the lines driven.
  try {
    all_off();
  } catch (const std::exception& error) {
    spdlog::error("could not switch the GPIO relays off before releasing them: {}", error.what());
  }
  try {
    lines_->release();
  } catch (const std::exception& error) {
    spdlog::error("could not release the GPIO relay lines: {}", error.what());
  }
}

int GpioRelayBank::channel_count() const {
  return static_cast<int>(config_.lines.size());
}

void GpioRelayBank::set(int channel, bool on) {
  if (channel < 0 || channel >= channel_count()) {
    throw std::out_of_range("relay channel " + std::to_string(channel) + " of a " +
                            std::to_string(channel_count()) + "-channel GPIO relay bank");
  }
  std::lock_guard lock(mutex_);
  std::vector<bool> values = state_;
  values[static_cast<std::size_t>(channel)] = on;
  drive(values, "switching relay channel " + std::to_string(channel) + " (line " +
                    std::to_string(config_.lines[static_cast<std::size_t>(channel)]) + ") " +
                    (on ? "on" : "off"));
}

void GpioRelayBank::all_off() {
  std::lock_guard lock(mutex_);
  drive(std::vector<bool>(state_.size(), false), "switching all relays off");
}

std::optional<std::vector<bool>> GpioRelayBank::read_back() {
  std::lock_guard lock(mutex_);
  try {
    return lines_->get_values();
  } catch (const std::system_error& error) {
    throw gpio_detail::line_fault(error, chip_name_,
                                  "reading back lines " + join_offsets(config_.lines));
  }
}

std::string GpioRelayBank::describe() const {
  return description_;
}

// Every switch writes all lines, so one call leaves the whole bank in a known state.
void GpioRelayBank::drive(const std::vector<bool>& values, const std::string& action) {
  try {
    lines_->set_values(values);
  } catch (const std::system_error& error) {
    throw gpio_detail::line_fault(error, chip_name_, action);
  }
  state_ = values;
}

std::unique_ptr<RelayBank> open_gpio_relay_bank(const config::GpioRelays& config) {
  const std::unique_ptr<GpioChipPort> port = make_libgpiod_port();
  return std::make_unique<GpioRelayBank>(*port, config);
}

}  // namespace horizon::drivers
