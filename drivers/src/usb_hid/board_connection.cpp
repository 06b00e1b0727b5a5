#include "board_connection.hpp"

#include <utility>

#include "dcttech_protocol.hpp"

namespace horizon::drivers::usb_hid {

BoardConnection::BoardConnection(UsbBus& bus, UsbDeviceInfo device, UsbHandle handle)
    : bus_(&bus), device_(std::move(device)), handle_(handle) {}

BoardConnection::~BoardConnection() {
  end();
}

BoardConnection::BoardConnection(BoardConnection&& other) noexcept
    : bus_(other.bus_),
      device_(std::move(other.device_)),
      handle_(other.handle_),
      open_(std::exchange(other.open_, false)),
      claimed_(std::exchange(other.claimed_, false)) {}

BoardConnection& BoardConnection::operator=(BoardConnection&& other) noexcept {
  if (this != &other) {
    end();
    bus_ = other.bus_;
    device_ = std::move(other.device_);
    handle_ = other.handle_;
    open_ = std::exchange(other.open_, false);
    claimed_ = std::exchange(other.claimed_, false);
  }
  return *this;
}

int BoardConnection::claim() {
  // Linux binds usbhid to the board; auto-detach unbinds it for the claim and
  // rebinds it on release. Where the platform has no such driver, claiming works without.
  const int detach = bus_->set_auto_detach_kernel_driver(handle_, true);
  if (detach != usb_status::kSuccess && detach != usb_status::kNotSupported) {
    return detach;
  }
  const int status = bus_->claim_interface(handle_, dcttech::kInterface);
  claimed_ = status == usb_status::kSuccess;
  return status;
}

void BoardConnection::end() {
  if (claimed_) {
    // After an unplug this fails with NO_DEVICE; the handle must still be closed.
    bus_->release_interface(handle_, dcttech::kInterface);
    claimed_ = false;
  }
  if (open_) {
    bus_->close(handle_);
    open_ = false;
  }
}

}  // namespace horizon::drivers::usb_hid
