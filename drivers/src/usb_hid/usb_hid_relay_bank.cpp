// Placeholder until the USB HID relay backend lands (issue 6); replaced by it.
#include "horizon/drivers/usb_hid_relay_bank.hpp"

#include "horizon/drivers/hardware_fault.hpp"

namespace horizon::drivers {

std::unique_ptr<RelayBank> open_usb_hid_relay_bank(const config::UsbHidRelays& /*config*/) {
  throw HardwareFault(FaultCode::Unsupported, "the USB HID relay backend is not built yet");
}

}  // namespace horizon::drivers
