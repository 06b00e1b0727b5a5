#include "board_faults.hpp"

#include "dcttech_protocol.hpp"
#include "horizon/drivers/usb_hid/usb_bus.hpp"

namespace horizon::drivers::usb_hid {

namespace {

HardwareFault gone_fault(const std::string& board, int status, const std::string& action) {
  // NO_DEVICE is certain: the board is off the bus and unpowered. IO and PIPE
  // can also come from a board that is still plugged in, with relays still on.
  const std::string unplug =
      status == usb_status::kNoDevice
          ? ""
          : " (if it is still plugged in, unplug it: only then are its relays surely off)";
  return HardwareFault(
      FaultCode::DeviceGone,
      board + " disappeared from the USB bus while " + action + " (" + usb_status_name(status) +
          "); its relays drop with USB power, so the lamps are off" + unplug + "; check the cable");
}

HardwareFault timeout_fault(const std::string& board, const std::string& action) {
  return HardwareFault(FaultCode::IoError,
                       board + " did not answer within " + std::to_string(dcttech::kTimeoutMs) +
                           " ms while " + action +
                           "; its relays may be in any state, so unplug the board to switch the "
                           "lamps off, then replug it");
}

}  // namespace

bool means_board_gone(int status) {
  return status == usb_status::kNoDevice || status == usb_status::kIo ||
         status == usb_status::kPipe;
}

HardwareFault transfer_fault(const std::string& board, int status, const std::string& action) {
  if (means_board_gone(status)) {
    return gone_fault(board, status, action);
  }
  if (status == usb_status::kTimeout) {
    return timeout_fault(board, action);
  }
  const std::string what = status >= 0 ? "moved " + std::to_string(status) + " of " +
                                             std::to_string(dcttech::kReportSize) + " bytes"
                                       : "failed (" + usb_status_name(status) + ")";
  return HardwareFault(FaultCode::IoError,
                       board + ": the USB transfer " + what + " while " + action +
                           "; unplug the board to be sure the lamps are off, then replug it");
}

HardwareFault gone_earlier_fault(const std::string& board) {
  return HardwareFault(FaultCode::DeviceGone,
                       board +
                           " has disappeared from the USB bus; its relays drop with USB "
                           "power, so the lamps are off; check the cable and restart horizond");
}

}  // namespace horizon::drivers::usb_hid
