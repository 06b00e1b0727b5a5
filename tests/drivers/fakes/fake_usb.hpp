#pragma once

// A USB bus for the USB HID relay backend's tests: behind the UsbBus seam it
// emulates dcttech relay boards (the feature-report protocol, N relays, a
// serial), other V-USB devices sharing their id, and the faults the field
// brings (a stuck relay, an unplug or a hang after K transfers, a board claimed by
// another process, the kernel's HID driver bound). It records every call.

#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "horizon/drivers/usb_hid/usb_bus.hpp"

namespace horizon::drivers::usb_hid::fakes {

struct FakeUsbDevice {
  // What the descriptors say.
  std::string name;  // "1-2": bus 1, port 2, as in the call log
  std::uint8_t bus = 1;
  std::vector<std::uint8_t> ports;
  std::uint16_t vendor_id = 0x16c0;
  std::uint16_t product_id = 0x05df;
  std::string manufacturer = "www.dcttech.com";
  std::string product = "USBRelay8";

  // The emulated board: a non-relay device stalls every HID class request.
  bool speaks_relay_protocol = true;
  std::string serial = "ABCDE";
  int relay_count = 8;
  std::uint8_t relays_on = 0;

  // Fault modes.
  std::uint8_t stuck_on = 0;   // relays that stay on whatever they are told (welded)
  std::uint8_t stuck_off = 0;  // relays that never switch on
  // K transfers succeed, then every one fails with failure_status: kNoDevice is
  // an unplug (the device leaves the bus), kIo or kPipe a dying link, kTimeout
  // a hung firmware.
  std::optional<int> fails_after_transfers;
  int failure_status = usb_status::kNoDevice;
  bool claimed_by_other_process = false;
  int open_status = usb_status::kSuccess;  // e.g. kAccess without the udev rule
  bool auto_detach_supported = true;

  // State the tests inspect.
  bool present = true;
  bool kernel_driver_attached = true;  // Linux binds usbhid to every HID device
  bool auto_detach = false;
  bool detached_by_us = false;
  bool claimed = false;
  int open_handles = 0;
  int transfers = 0;
  bool closed_while_claimed = false;
};

class FakeUsb {
 public:
  FakeUsb();
  ~FakeUsb();
  FakeUsb(const FakeUsb&) = delete;
  FakeUsb& operator=(const FakeUsb&) = delete;

  // A dcttech board "USBRelay<relays>" at the next port of bus 1.
  FakeUsbDevice& add_relay_board(const std::string& serial, int relays = 8);
  // Another V-USB device with the shared 16c0:05df id.
  FakeUsbDevice& add_other_device(const std::string& manufacturer, const std::string& product);

  // A bus that forwards to this one; the FakeUsb must outlive it.
  std::unique_ptr<UsbBus> bus();

  const std::vector<std::string>& calls() const { return calls_; }
  void clear_calls() { calls_.clear(); }

 private:
  class Bus;
  FakeUsbDevice* device_of(UsbHandle handle);
  FakeUsbDevice& add_device();
  void log(std::string call, int status);

  int find_devices(std::uint16_t vendor_id, std::uint16_t product_id,
                   std::vector<UsbDeviceInfo>& found);
  int open(const UsbDeviceInfo& info, UsbHandle& handle);
  int read_string(UsbHandle handle, std::uint8_t index, std::string& text);
  int set_auto_detach_kernel_driver(UsbHandle handle, bool enable);
  int claim_interface(UsbHandle handle, int interface_number);
  int release_interface(UsbHandle handle, int interface_number);
  int control_out(UsbHandle handle, const ControlSetup& setup, std::span<const std::uint8_t> data,
                  unsigned timeout_ms);
  int control_in(UsbHandle handle, const ControlSetup& setup, std::span<std::uint8_t> data,
                 unsigned timeout_ms);
  void close(UsbHandle handle);

  // The emulated device's side of a control transfer, after the bus's checks.
  int transfer_status(FakeUsbDevice& device, const ControlSetup& setup);
  int handle_set_report(FakeUsbDevice& device, const ControlSetup& setup,
                        std::span<const std::uint8_t> data);
  int handle_get_report(FakeUsbDevice& device, const ControlSetup& setup,
                        std::span<std::uint8_t> data);

  std::deque<FakeUsbDevice> devices_;   // a deque keeps references stable
  std::vector<FakeUsbDevice*> listed_;  // the last find_devices, by device_index
  std::map<int, FakeUsbDevice*> handles_;
  int next_handle_ = 1;
  std::vector<std::string> calls_;
};

}  // namespace horizon::drivers::usb_hid::fakes
