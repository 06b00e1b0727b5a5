#pragma once

// What the GPIO relay bank and operator input share: finding the chip named in
// the config, checking the lines before requesting them, and turning libgpiod's
// errno failures into HardwareFaults a technician can act on.

#include <functional>
#include <memory>
#include <string>
#include <system_error>
#include <vector>

#include "horizon/drivers/gpio/gpio_port.hpp"
#include "horizon/drivers/hardware_fault.hpp"

namespace horizon::drivers::gpio_detail {

inline constexpr const char* kConsumer = "horizond";

struct OpenedChip {
  std::unique_ptr<GpioChip> chip;
  GpioChipInfo info;
  std::string path;
};

// `spec` is a path (contains '/'), a chip name (gpiochip0) or a label
// (pinctrl-bcm2711). Throws DeviceNotFound listing the chips present.
OpenedChip open_chip(GpioChipPort& port, const std::string& spec);

// What each requested line is for, for messages: e.g. "relay channel 3".
using LineRole = std::function<std::string(std::size_t index)>;

// Checks every offset exists and is free, then requests the lines. Throws
// DeviceNotFound (no such offset), DeviceBusy (held by another consumer) or
// IoError.
std::unique_ptr<GpioLineRequest> request_lines(OpenedChip& chip,
                                               const GpioLineRequestConfig& config,
                                               const LineRole& role);

// A failure of an operation on lines already held, e.g. the chip unplugged.
HardwareFault line_fault(const std::system_error& error, const std::string& chip_name,
                         const std::string& action);

// "5, 6, 13"
std::string join_offsets(const std::vector<unsigned>& offsets);

}  // namespace horizon::drivers::gpio_detail
