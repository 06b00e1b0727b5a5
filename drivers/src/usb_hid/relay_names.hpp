#pragma once

// How the backend's messages name relays: the board's 1-based number, which is
// what its silkscreen and usbrelay show, with our 0-based channel beside it.

#include <cstdint>
#include <string>

namespace horizon::drivers::usb_hid {

std::string relay_name(int relay);  // "relay 3 (channel 2)"

// "relays 1, 3" or "none" (the relays among `count` whose bits are set).
std::string relays_on_list(std::uint8_t relays_on, int count);

// "relay 3 (channel 2) should be on but the board reports it off"; every relay that differs.
std::string mismatch_sentence(std::uint8_t expected, std::uint8_t reported, int count);

}  // namespace horizon::drivers::usb_hid
