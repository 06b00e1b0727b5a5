#pragma once

// The dcttech USB HID relay boards (16c0:05df, "USBRelayN") through libusb.

#include <memory>

#include "horizon/config/rig_config.hpp"
#include "horizon/drivers/relay_bank.hpp"

namespace horizon::drivers {

// Finds the board by serial (or the only one present), claims it and switches
// every relay off. Throws HardwareFault (DeviceNotFound, DeviceBusy) naming it.
std::unique_ptr<RelayBank> open_usb_hid_relay_bank(const config::UsbHidRelays& config);

}  // namespace horizon::drivers
