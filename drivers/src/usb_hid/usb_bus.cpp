#include "horizon/drivers/usb_hid/usb_bus.hpp"

#include <array>
#include <utility>

namespace horizon::drivers::usb_hid {

std::string usb_status_name(int status) {
  static constexpr std::array<std::pair<int, const char*>, 14> kNames{{
      {usb_status::kSuccess, "LIBUSB_SUCCESS"},
      {usb_status::kIo, "LIBUSB_ERROR_IO"},
      {usb_status::kInvalidParam, "LIBUSB_ERROR_INVALID_PARAM"},
      {usb_status::kAccess, "LIBUSB_ERROR_ACCESS"},
      {usb_status::kNoDevice, "LIBUSB_ERROR_NO_DEVICE"},
      {usb_status::kNotFound, "LIBUSB_ERROR_NOT_FOUND"},
      {usb_status::kBusy, "LIBUSB_ERROR_BUSY"},
      {usb_status::kTimeout, "LIBUSB_ERROR_TIMEOUT"},
      {usb_status::kOverflow, "LIBUSB_ERROR_OVERFLOW"},
      {usb_status::kPipe, "LIBUSB_ERROR_PIPE"},
      {usb_status::kInterrupted, "LIBUSB_ERROR_INTERRUPTED"},
      {usb_status::kNoMem, "LIBUSB_ERROR_NO_MEM"},
      {usb_status::kNotSupported, "LIBUSB_ERROR_NOT_SUPPORTED"},
      {usb_status::kOther, "LIBUSB_ERROR_OTHER"},
  }};
  for (const auto& [code, name] : kNames) {
    if (code == status) {
      return name;
    }
  }
  return "libusb status " + std::to_string(status);
}

std::string usb_location(const UsbDeviceInfo& device) {
  std::string ports;
  for (const std::uint8_t port : device.ports) {
    ports += (ports.empty() ? "" : ".") + std::to_string(port);
  }
  return "bus " + std::to_string(device.bus) + " port " + (ports.empty() ? "?" : ports);
}

}  // namespace horizon::drivers::usb_hid
