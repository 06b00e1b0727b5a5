#pragma once

// The seam between the USB HID relay backend and libusb-1.0: only the calls the
// backend makes, each returning a libusb status code, so that tests can put a
// device-emulating fake behind it. The one real implementation is make_libusb_bus().

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace horizon::drivers::usb_hid {

// libusb's return codes (enum libusb_error), repeated here so that fakes and
// tests need not include libusb.h; the real bus checks they are the same values.
namespace usb_status {
inline constexpr int kSuccess = 0;
inline constexpr int kIo = -1;
inline constexpr int kInvalidParam = -2;
inline constexpr int kAccess = -3;
inline constexpr int kNoDevice = -4;
inline constexpr int kNotFound = -5;
inline constexpr int kBusy = -6;
inline constexpr int kTimeout = -7;
inline constexpr int kOverflow = -8;
inline constexpr int kPipe = -9;
inline constexpr int kInterrupted = -10;
inline constexpr int kNoMem = -11;
inline constexpr int kNotSupported = -12;
inline constexpr int kOther = -99;
}  // namespace usb_status

// libusb's name of a status code, e.g. "LIBUSB_ERROR_NO_DEVICE".
std::string usb_status_name(int status);

// One device found on the bus, as its device descriptor and topology describe it.
struct UsbDeviceInfo {
  std::uint16_t vendor_id = 0;
  std::uint16_t product_id = 0;
  std::uint8_t manufacturer_index = 0;  // string descriptor indices; 0: none
  std::uint8_t product_index = 0;
  std::uint8_t bus = 0;
  std::vector<std::uint8_t> ports;  // port numbers from the root hub, e.g. {1, 4}
  std::size_t device_index = 0;     // the bus's own handle on the device, for open()
};

// "bus 1 port 1.4": where a technician finds the device with lsusb -t.
std::string usb_location(const UsbDeviceInfo& device);

// An open device, as the bus numbers it; meaningless to any other bus.
struct UsbHandle {
  int id = -1;
  friend bool operator==(const UsbHandle&, const UsbHandle&) = default;
};

// The eight bytes of a control transfer's setup packet besides wLength.
struct ControlSetup {
  std::uint8_t request_type = 0;  // bmRequestType
  std::uint8_t request = 0;       // bRequest
  std::uint16_t value = 0;        // wValue
  std::uint16_t index = 0;        // wIndex
};

class UsbBus {
 public:
  virtual ~UsbBus() = default;

  // Devices with this vendor and product id; replaces the previous listing.
  virtual int find_devices(std::uint16_t vendor_id, std::uint16_t product_id,
                           std::vector<UsbDeviceInfo>& found) = 0;
  virtual int open(const UsbDeviceInfo& device, UsbHandle& handle) = 0;
  // The string descriptor `index` in ASCII (libusb_get_string_descriptor_ascii).
  virtual int read_string(UsbHandle handle, std::uint8_t index, std::string& text) = 0;
  virtual int set_auto_detach_kernel_driver(UsbHandle handle, bool enable) = 0;
  virtual int claim_interface(UsbHandle handle, int interface_number) = 0;
  virtual int release_interface(UsbHandle handle, int interface_number) = 0;
  // Return the number of bytes transferred, or a negative status.
  virtual int control_out(UsbHandle handle, const ControlSetup& setup,
                          std::span<const std::uint8_t> data, unsigned timeout_ms) = 0;
  virtual int control_in(UsbHandle handle, const ControlSetup& setup, std::span<std::uint8_t> data,
                         unsigned timeout_ms) = 0;
  virtual void close(UsbHandle handle) = 0;
};

// The bus on libusb-1.0, owning its libusb context. Throws HardwareFault
// (DeviceNotFound) when libusb cannot start, e.g. no USB bus is visible.
std::unique_ptr<UsbBus> make_libusb_bus();

}  // namespace horizon::drivers::usb_hid
