#include "relay_names.hpp"

namespace horizon::drivers::usb_hid {

namespace {

bool is_on(std::uint8_t relays_on, int relay) {
  return (relays_on >> (relay - 1) & 1U) != 0;
}

}  // namespace

std::string relay_name(int relay) {
  return "relay " + std::to_string(relay) + " (channel " + std::to_string(relay - 1) + ")";
}

std::string relays_on_list(std::uint8_t relays_on, int count) {
  std::string list;
  for (int relay = 1; relay <= count; ++relay) {
    if (is_on(relays_on, relay)) {
      list += (list.empty() ? "" : ", ") + std::to_string(relay);
    }
  }
  return list.empty() ? "none"
                      : (list.find(',') == std::string::npos ? "relay " : "relays ") + list;
}

std::string mismatch_sentence(std::uint8_t expected, std::uint8_t reported, int count) {
  std::string sentence;
  for (int relay = 1; relay <= count; ++relay) {
    const bool want = is_on(expected, relay);
    if (want != is_on(reported, relay)) {
      sentence += (sentence.empty() ? "" : " and ") + relay_name(relay) + " should be " +
                  (want ? "on" : "off") + " but the board reports it " + (want ? "off" : "on");
    }
  }
  return sentence;
}

}  // namespace horizon::drivers::usb_hid
