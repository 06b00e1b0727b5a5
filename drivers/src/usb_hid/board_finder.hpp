#pragma once

#include <string>

#include "board_connection.hpp"
#include "horizon/config/rig_config.hpp"

namespace horizon::drivers::usb_hid {

// A dcttech board, opened and claimed, with what it says about itself.
struct FoundBoard {
  BoardConnection connection;
  std::string product;  // "USBRelay8"
  int relay_count = 0;
  std::string serial;
  std::uint8_t relays_on = 0;  // as found, before anything was switched
};

// Opens every 16c0:05df device, keeps the dcttech relay boards, and returns the
// one with the configured serial (or the only one), closing the others. Throws
// HardwareFault: DeviceNotFound (none, several without a serial, or the wrong
// relay count) or DeviceBusy (claimed by another program).
FoundBoard find_board(UsbBus& bus, const config::UsbHidRelays& config);

}  // namespace horizon::drivers::usb_hid
