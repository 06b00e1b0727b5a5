#include "dcttech_protocol.hpp"

#include <cctype>

namespace horizon::drivers::usb_hid::dcttech {

namespace {

// bmRequestType: class request to an interface; bit 7 gives the direction.
constexpr std::uint8_t kClassInterfaceOut = 0x21;
constexpr std::uint8_t kClassInterfaceIn = 0xA1;
constexpr std::uint8_t kGetReport = 0x01;
constexpr std::uint8_t kSetReport = 0x09;
// wValue: report type in the high byte (3 = feature), report id 0 in the low one.
constexpr std::uint16_t kFeatureReport0 = 0x0300;

constexpr std::uint8_t kSwitchOn = 0xFF;
constexpr std::uint8_t kSwitchOff = 0xFD;
constexpr std::uint8_t kAllOff = 0xFC;

Report command(std::uint8_t code, int relay) {
  Report report{};
  report[0] = code;
  report[1] = static_cast<std::uint8_t>(relay);
  return report;
}

}  // namespace

ControlSetup set_feature_setup() {
  return {kClassInterfaceOut, kSetReport, kFeatureReport0, static_cast<std::uint16_t>(kInterface)};
}

ControlSetup get_feature_setup() {
  return {kClassInterfaceIn, kGetReport, kFeatureReport0, static_cast<std::uint16_t>(kInterface)};
}

Report switch_on_command(int relay) {
  return command(kSwitchOn, relay);
}
Report switch_off_command(int relay) {
  return command(kSwitchOff, relay);
}
Report all_off_command() {
  return command(kAllOff, 0);
}

std::optional<int> relay_count_of_product(std::string_view product) {
  if (product.size() != kProductPrefix.size() + 1 || !product.starts_with(kProductPrefix)) {
    return std::nullopt;
  }
  const int count = product.back() - '0';
  if (count < 1 || count > kMaxRelays) {
    return std::nullopt;
  }
  return count;
}

BoardState parse_state(const Report& report) {
  BoardState state;
  for (std::size_t i = 0; i < kSerialSize && report[i] != 0; ++i) {
    // A serial is printable ASCII; anything else is shown, not trusted.
    state.serial += std::isprint(report[i]) != 0 ? static_cast<char>(report[i]) : '?';
  }
  state.relays_on = report[kStateByte];
  return state;
}

int send_command(UsbBus& bus, UsbHandle handle, const Report& command) {
  return bus.control_out(handle, set_feature_setup(), command, kTimeoutMs);
}

int read_state(UsbBus& bus, UsbHandle handle, Report& report) {
  report.fill(0);
  return bus.control_in(handle, get_feature_setup(), report, kTimeoutMs);
}

}  // namespace horizon::drivers::usb_hid::dcttech
