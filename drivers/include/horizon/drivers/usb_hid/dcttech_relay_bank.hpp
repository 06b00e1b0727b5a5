#pragma once

// The dcttech USB HID relay board backend over any UsbBus, so that tests can
// run it against an emulated board; open_usb_hid_relay_bank() passes libusb.

#include <memory>

#include "horizon/config/rig_config.hpp"
#include "horizon/drivers/relay_bank.hpp"
#include "horizon/drivers/usb_hid/usb_bus.hpp"

namespace horizon::drivers::usb_hid {

// Finds the board on `bus` (by serial, or the only one), claims interface 0 and
// switches every relay off, verified. Every switch is read back afterwards.
// Throws HardwareFault: DeviceNotFound, DeviceBusy, DeviceGone, ReadBackMismatch, IoError.
std::unique_ptr<RelayBank> open_dcttech_relay_bank(const config::UsbHidRelays& config,
                                                   std::unique_ptr<UsbBus> bus);

}  // namespace horizon::drivers::usb_hid
