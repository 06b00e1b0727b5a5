#pragma once

#include "horizon/drivers/usb_hid/usb_bus.hpp"

namespace horizon::drivers::usb_hid {

// An open USB device, and interface 0 once claimed: released and closed when
// the connection ends, so no error path leaves a board claimed.
class BoardConnection {
 public:
  BoardConnection(UsbBus& bus, UsbDeviceInfo device, UsbHandle handle);
  ~BoardConnection();
  BoardConnection(BoardConnection&& other) noexcept;
  BoardConnection& operator=(BoardConnection&& other) noexcept;
  BoardConnection(const BoardConnection&) = delete;
  BoardConnection& operator=(const BoardConnection&) = delete;

  // Enables auto-detach of the kernel's HID driver, then claims interface 0.
  // Returns the libusb status of the first call that fails.
  int claim();

  UsbBus& bus() const { return *bus_; }
  UsbHandle handle() const { return handle_; }
  const UsbDeviceInfo& device() const { return device_; }

 private:
  void end();

  UsbBus* bus_;
  UsbDeviceInfo device_;
  UsbHandle handle_;
  bool open_ = true;
  bool claimed_ = false;
};

}  // namespace horizon::drivers::usb_hid
