#include "horizon/drivers/usb_hid_relay_bank.hpp"

#include "horizon/drivers/usb_hid/dcttech_relay_bank.hpp"
#include "horizon/drivers/usb_hid/usb_bus.hpp"

namespace horizon::drivers {

std::unique_ptr<RelayBank> open_usb_hid_relay_bank(const config::UsbHidRelays& config) {
  return usb_hid::open_dcttech_relay_bank(config, usb_hid::make_libusb_bus());
}

}  // namespace horizon::drivers
