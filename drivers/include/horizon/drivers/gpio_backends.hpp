#pragma once

// GPIO relays and operator controls through libgpiod (1.6 on bookworm, 2.x on
// Debian 13 and Raspberry Pi OS; the version is chosen at build time).

#include <memory>

#include "horizon/config/rig_config.hpp"
#include "horizon/drivers/operator_input.hpp"
#include "horizon/drivers/relay_bank.hpp"

namespace horizon::drivers {

// Requests every configured line as an output, initially off, with consumer
// "horizond". Throws HardwareFault (DeviceNotFound, DeviceBusy) naming the chip
// and line.
std::unique_ptr<RelayBank> open_gpio_relay_bank(const config::GpioRelays& config);

// Requests the continue line (and the interlock line, when configured) as inputs.
std::unique_ptr<OperatorInput> open_gpio_operator_input(const config::GpioOperatorInput& config);

}  // namespace horizon::drivers
