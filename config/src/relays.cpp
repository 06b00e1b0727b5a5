#include <array>
#include <map>
#include <string_view>

#include "object_reader.hpp"
#include "sections.hpp"

namespace horizon::config {
namespace {

constexpr std::array<std::string_view, 3> kRelayBackends{"sim", "gpio", "usb-hid"};
// dcttech-style boards report a serial of at most five ASCII characters.
constexpr std::size_t kMaxUsbSerialLength = 5;

SimRelays read_sim_relays(const Json* block, const std::string& path, Issues& issues) {
  SimRelays sim;
  if (block == nullptr)
    return sim;
  ObjectReader in(*block, path, issues);
  in.optional("state_file", sim.state_file);
  in.reject_unknown_keys();
  return sim;
}

void check_distinct_lines(const std::vector<unsigned>& lines, const std::string& path,
                          Issues& issues) {
  std::map<unsigned, std::size_t> first_index_of;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const auto [found, inserted] = first_index_of.emplace(lines[i], i);
    if (!inserted)
      issues.add(index_path(path, i), "line " + std::to_string(lines[i]) +
                                          " is listed twice (also " +
                                          index_path(path, found->second) + ")");
  }
}

bool read_lines(ObjectReader& in, std::vector<unsigned>& lines) {
  const Json* value = in.required_child("lines");
  const std::string path = in.path_of("lines");
  if (value == nullptr || !read_array(*value, path, in.issues(), lines, gpio_offset()))
    return false;
  if (lines.empty()) {
    in.issues().add(path, "must list one line per relay channel, got none");
    return false;
  }
  check_distinct_lines(lines, path, in.issues());
  return true;
}

// One boolean for every line, or an array with one per line: boards with
// mixed relay modules exist.
void read_active_low(ObjectReader& in, std::size_t line_count, bool lines_valid,
                     std::vector<bool>& active_low) {
  const Json* value = in.required_child("active_low");
  const std::string path = in.path_of("active_low");
  if (value == nullptr)
    return;
  if (value->is_boolean()) {
    active_low.assign(line_count, value->get<bool>());
  } else if (value->is_array()) {
    if (read_array(*value, path, in.issues(), active_low) && lines_valid &&
        active_low.size() != line_count)
      in.issues().add(path, "expected " + std::to_string(line_count) +
                                " booleans (one per line), got " +
                                std::to_string(active_low.size()));
  } else {
    in.issues().add(path, "expected true, false or an array of booleans (one per line), got " +
                              describe_kind(*value));
  }
}

GpioRelays read_gpio_relays(const Json& block, const std::string& path, Issues& issues) {
  GpioRelays gpio;
  ObjectReader in(block, path, issues);
  in.required("chip", gpio.chip, non_empty());
  const bool lines_valid = read_lines(in, gpio.lines);
  read_active_low(in, gpio.lines.size(), lines_valid, gpio.active_low);
  in.reject_unknown_keys();
  return gpio;
}

Problem check_usb_serial(const std::string& serial) {
  if (serial.size() <= kMaxUsbSerialLength)
    return std::nullopt;
  return "a USB HID relay board's serial has at most 5 characters, got " + in_quotes(serial);
}

UsbHidRelays read_usb_hid_relays(const Json* block, const std::string& path, Issues& issues) {
  UsbHidRelays usb;
  if (block == nullptr)
    return usb;
  ObjectReader in(*block, path, issues);
  in.optional("serial", usb.serial, check_usb_serial);
  in.optional("channels", usb.channels, one_of_numbers({1, 2, 4, 8}));
  in.reject_unknown_keys();
  return usb;
}

RelayConfig::Params read_relay_params(const BackendChoice& choice, Issues& issues) {
  if (choice.name == "gpio") {
    if (choice.block == nullptr) {
      issues.add(choice.block_path, "missing required key");
      return GpioRelays{};
    }
    return read_gpio_relays(*choice.block, choice.block_path, issues);
  }
  if (choice.name == "usb-hid")
    return read_usb_hid_relays(choice.block, choice.block_path, issues);
  return read_sim_relays(choice.block, choice.block_path, issues);
}

}  // namespace

RelayConfig read_relays(const Json& value, const std::string& path, Issues& issues) {
  RelayConfig relays;
  ObjectReader in(value, path, issues);
  const BackendChoice choice = read_backend(in, kRelayBackends, kRelayBackends);
  relays.backend = choice.name;
  if (!choice.name.empty())
    relays.params = read_relay_params(choice, issues);
  in.reject_unknown_keys();
  return relays;
}

}  // namespace horizon::config
