#pragma once

// The dcttech USB HID relay boards' protocol (the same one usbrelay and
// hidusb-relay-cmd speak): 8-byte HID feature reports, report id 0, on the
// control endpoint. Relays are numbered 1..N on the board.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "horizon/drivers/usb_hid/usb_bus.hpp"

namespace horizon::drivers::usb_hid::dcttech {

// 16c0:05df is V-USB's shared id for HID devices, so the strings tell the boards apart.
inline constexpr std::uint16_t kVendorId = 0x16c0;
inline constexpr std::uint16_t kProductId = 0x05df;
inline constexpr std::string_view kManufacturer = "www.dcttech.com";
inline constexpr std::string_view kProductPrefix = "USBRelay";
inline constexpr int kMaxRelays = 8;
inline constexpr int kInterface = 0;
inline constexpr std::size_t kReportSize = 8;
inline constexpr std::size_t kSerialSize = 5;
inline constexpr std::size_t kStateByte = 7;

using Report = std::array<std::uint8_t, kReportSize>;

// SET_REPORT / GET_REPORT of feature report 0 on interface 0.
ControlSetup set_feature_setup();
ControlSetup get_feature_setup();

Report switch_on_command(int relay);
Report switch_off_command(int relay);
Report all_off_command();

// 4 for "USBRelay4"; nothing for any other product string.
std::optional<int> relay_count_of_product(std::string_view product);

// What GET_REPORT answers: the serial (bytes 0-4, up to the first NUL) and the
// relays that are on (byte 7, bit n-1 = relay n).
struct BoardState {
  std::string serial;
  std::uint8_t relays_on = 0;
};
BoardState parse_state(const Report& report);

// One transfer each, with the protocol's timeout; the result is the byte count
// or a negative libusb status.
inline constexpr unsigned kTimeoutMs = 1000;
int send_command(UsbBus& bus, UsbHandle handle, const Report& command);
int read_state(UsbBus& bus, UsbHandle handle, Report& report);

}  // namespace horizon::drivers::usb_hid::dcttech
