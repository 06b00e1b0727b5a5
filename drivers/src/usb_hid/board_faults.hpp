#pragma once

// The faults of a claimed board, each a sentence a technician can act on.
// `board` names it ("the USB relay board (serial ABCDE)"), `action` says what
// the backend was doing ("switching relay 3 (channel 2) on").

#include <string>

#include "horizon/drivers/hardware_fault.hpp"

namespace horizon::drivers::usb_hid {

// NO_DEVICE, IO and PIPE: the board has left the bus, or its USB link died.
bool means_board_gone(int status);

// A transfer that failed (negative libusb status) or moved too few bytes.
HardwareFault transfer_fault(const std::string& board, int status, const std::string& action);

// Any call after the board was found gone.
HardwareFault gone_earlier_fault(const std::string& board);

}  // namespace horizon::drivers::usb_hid
