#include "fake_usb.hpp"

#include <algorithm>
#include <cstdio>

namespace horizon::drivers::usb_hid::fakes {

namespace {

// The HID class requests of the dcttech protocol, as the device firmware sees them.
constexpr std::uint8_t kClassInterfaceOut = 0x21;
constexpr std::uint8_t kClassInterfaceIn = 0xA1;
constexpr std::uint8_t kSetReport = 0x09;
constexpr std::uint8_t kGetReport = 0x01;
constexpr std::uint16_t kFeatureReport0 = 0x0300;
constexpr std::size_t kReportSize = 8;
constexpr std::uint8_t kManufacturerIndex = 1;
constexpr std::uint8_t kProductIndex = 2;

std::string hex(unsigned value, int digits) {
  char text[8];
  std::snprintf(text, sizeof text, "%0*x", digits, value);
  return text;
}

std::string setup_text(const ControlSetup& setup) {
  return hex(setup.request_type, 2) + " " + hex(setup.request, 2) + " " + hex(setup.value, 4) +
         " " + hex(setup.index, 4);
}

std::string bytes_text(std::span<const std::uint8_t> data) {
  std::string text;
  for (const std::uint8_t byte : data) {
    text += (text.empty() ? "" : " ") + hex(byte, 2);
  }
  return "[" + text + "]";
}

std::uint8_t all_relays(const FakeUsbDevice& device) {
  return static_cast<std::uint8_t>((1U << device.relay_count) - 1U);
}

}  // namespace

class FakeUsb::Bus final : public UsbBus {
 public:
  explicit Bus(FakeUsb& usb) : usb_(usb) {}
  int find_devices(std::uint16_t vendor_id, std::uint16_t product_id,
                   std::vector<UsbDeviceInfo>& found) override {
    return usb_.find_devices(vendor_id, product_id, found);
  }
  int open(const UsbDeviceInfo& device, UsbHandle& handle) override {
    return usb_.open(device, handle);
  }
  int read_string(UsbHandle handle, std::uint8_t index, std::string& text) override {
    return usb_.read_string(handle, index, text);
  }
  int set_auto_detach_kernel_driver(UsbHandle handle, bool enable) override {
    return usb_.set_auto_detach_kernel_driver(handle, enable);
  }
  int claim_interface(UsbHandle handle, int interface_number) override {
    return usb_.claim_interface(handle, interface_number);
  }
  int release_interface(UsbHandle handle, int interface_number) override {
    return usb_.release_interface(handle, interface_number);
  }
  int control_out(UsbHandle handle, const ControlSetup& setup, std::span<const std::uint8_t> data,
                  unsigned timeout_ms) override {
    return usb_.control_out(handle, setup, data, timeout_ms);
  }
  int control_in(UsbHandle handle, const ControlSetup& setup, std::span<std::uint8_t> data,
                 unsigned timeout_ms) override {
    return usb_.control_in(handle, setup, data, timeout_ms);
  }
  void close(UsbHandle handle) override { usb_.close(handle); }

 private:
  FakeUsb& usb_;
};

FakeUsb::FakeUsb() = default;
FakeUsb::~FakeUsb() = default;

std::unique_ptr<UsbBus> FakeUsb::bus() {
  return std::make_unique<Bus>(*this);
}

FakeUsbDevice& FakeUsb::add_device() {
  FakeUsbDevice& device = devices_.emplace_back();
  device.ports = {static_cast<std::uint8_t>(devices_.size())};
  device.name = std::to_string(device.bus) + "-" + std::to_string(device.ports.front());
  return device;
}

FakeUsbDevice& FakeUsb::add_relay_board(const std::string& serial, int relays) {
  FakeUsbDevice& device = add_device();
  device.serial = serial;
  device.relay_count = relays;
  device.product = "USBRelay" + std::to_string(relays);
  return device;
}

FakeUsbDevice& FakeUsb::add_other_device(const std::string& manufacturer,
                                         const std::string& product) {
  FakeUsbDevice& device = add_device();
  device.manufacturer = manufacturer;
  device.product = product;
  device.speaks_relay_protocol = false;
  return device;
}

void FakeUsb::log(std::string call, int status) {
  if (status < 0) {
    call += " -> " + usb_status_name(status);
  }
  calls_.push_back(std::move(call));
}

FakeUsbDevice* FakeUsb::device_of(UsbHandle handle) {
  const auto found = handles_.find(handle.id);
  return found == handles_.end() ? nullptr : found->second;
}

int FakeUsb::find_devices(std::uint16_t vendor_id, std::uint16_t product_id,
                          std::vector<UsbDeviceInfo>& found) {
  found.clear();
  listed_.clear();
  for (FakeUsbDevice& device : devices_) {
    if (device.present && device.vendor_id == vendor_id && device.product_id == product_id) {
      found.push_back({device.vendor_id, device.product_id, kManufacturerIndex, kProductIndex,
                       device.bus, device.ports, listed_.size()});
      listed_.push_back(&device);
    }
  }
  log("find " + hex(vendor_id, 4) + ":" + hex(product_id, 4), usb_status::kSuccess);
  return usb_status::kSuccess;
}

int FakeUsb::open(const UsbDeviceInfo& info, UsbHandle& handle) {
  if (info.device_index >= listed_.size()) {
    log("open ?", usb_status::kNotFound);
    return usb_status::kNotFound;
  }
  FakeUsbDevice& device = *listed_[info.device_index];
  const int status = device.present ? device.open_status : usb_status::kNoDevice;
  if (status == usb_status::kSuccess) {
    handle = UsbHandle{next_handle_++};
    handles_[handle.id] = &device;
    ++device.open_handles;
  }
  log("open " + device.name, status);
  return status;
}

int FakeUsb::read_string(UsbHandle handle, std::uint8_t index, std::string& text) {
  FakeUsbDevice* device = device_of(handle);
  text.clear();
  int status = usb_status::kSuccess;
  if (device == nullptr || !device->present) {
    status = device == nullptr ? usb_status::kInvalidParam : usb_status::kNoDevice;
  } else if (index == kManufacturerIndex) {
    text = device->manufacturer;
  } else if (index == kProductIndex) {
    text = device->product;
  } else {
    status = usb_status::kPipe;  // a device stalls a request for a string it lacks
  }
  log("string " + (device ? device->name : "?") + " #" + std::to_string(index), status);
  return status;
}

int FakeUsb::set_auto_detach_kernel_driver(UsbHandle handle, bool enable) {
  FakeUsbDevice* device = device_of(handle);
  int status = usb_status::kSuccess;
  if (device == nullptr) {
    status = usb_status::kInvalidParam;
  } else if (!device->auto_detach_supported) {
    status = usb_status::kNotSupported;
  } else {
    device->auto_detach = enable;
  }
  log("auto-detach " + (device ? device->name : "?") + (enable ? " on" : " off"), status);
  return status;
}

int FakeUsb::claim_interface(UsbHandle handle, int interface_number) {
  FakeUsbDevice* device = device_of(handle);
  int status = usb_status::kSuccess;
  if (device == nullptr || interface_number != 0) {
    status = device == nullptr ? usb_status::kInvalidParam : usb_status::kNotFound;
  } else if (!device->present) {
    status = usb_status::kNoDevice;
  } else if (device->claimed_by_other_process) {
    status = usb_status::kBusy;
  } else if (device->kernel_driver_attached && !device->auto_detach) {
    status = usb_status::kBusy;  // usbhid holds the interface
  } else {
    device->detached_by_us = device->kernel_driver_attached;
    device->kernel_driver_attached = false;
    device->claimed = true;
  }
  log("claim " + (device ? device->name : "?") + " #" + std::to_string(interface_number), status);
  return status;
}

int FakeUsb::release_interface(UsbHandle handle, int interface_number) {
  FakeUsbDevice* device = device_of(handle);
  int status = usb_status::kSuccess;
  if (device == nullptr || !device->claimed || interface_number != 0) {
    status = usb_status::kNotFound;
  } else {
    device->claimed = false;
    if (device->detached_by_us && device->auto_detach) {
      device->kernel_driver_attached = true;  // libusb rebinds what it detached
      device->detached_by_us = false;
    }
    status = device->present ? usb_status::kSuccess : usb_status::kNoDevice;
  }
  log("release " + (device ? device->name : "?") + " #" + std::to_string(interface_number), status);
  return status;
}

int FakeUsb::transfer_status(FakeUsbDevice& device, const ControlSetup& setup) {
  if (!device.present) {
    return usb_status::kNoDevice;
  }
  if (!device.claimed && (setup.request_type & 0x1F) == 0x01) {
    return usb_status::kBusy;  // usbfs refuses requests to an interface others hold
  }
  ++device.transfers;
  if (device.fails_after_transfers && device.transfers > *device.fails_after_transfers) {
    device.present = device.failure_status != usb_status::kNoDevice;
    return device.failure_status;
  }
  return usb_status::kSuccess;
}

int FakeUsb::handle_set_report(FakeUsbDevice& device, const ControlSetup& setup,
                               std::span<const std::uint8_t> data) {
  if (!device.speaks_relay_protocol || setup.request_type != kClassInterfaceOut ||
      setup.request != kSetReport || setup.value != kFeatureReport0 || setup.index != 0 ||
      data.size() != kReportSize) {
    return usb_status::kPipe;  // V-USB stalls what the firmware does not handle
  }
  const int relay = data[1];
  const bool valid_relay = relay >= 1 && relay <= device.relay_count;
  const auto bit = static_cast<std::uint8_t>(valid_relay ? 1U << (relay - 1) : 0U);
  switch (data[0]) {
    case 0xFF:
      device.relays_on |= bit;
      break;
    case 0xFD:
      device.relays_on &= static_cast<std::uint8_t>(~bit);
      break;
    case 0xFE:
      device.relays_on = all_relays(device);
      break;
    case 0xFC:
      device.relays_on = 0;
      break;
    default:
      break;  // unknown commands are ignored by the firmware
  }
  device.relays_on =
      static_cast<std::uint8_t>((device.relays_on | device.stuck_on) & ~device.stuck_off);
  return static_cast<int>(data.size());
}

int FakeUsb::handle_get_report(FakeUsbDevice& device, const ControlSetup& setup,
                               std::span<std::uint8_t> data) {
  if (!device.speaks_relay_protocol || setup.request_type != kClassInterfaceIn ||
      setup.request != kGetReport || setup.value != kFeatureReport0 || setup.index != 0 ||
      data.size() < kReportSize) {
    return usb_status::kPipe;
  }
  std::fill(data.begin(), data.end(), 0);
  std::copy_n(device.serial.begin(), std::min<std::size_t>(device.serial.size(), 5), data.begin());
  data[7] = device.relays_on;
  return static_cast<int>(kReportSize);
}

int FakeUsb::control_out(UsbHandle handle, const ControlSetup& setup,
                         std::span<const std::uint8_t> data, unsigned timeout_ms) {
  FakeUsbDevice* device = device_of(handle);
  int result = device == nullptr ? usb_status::kInvalidParam : transfer_status(*device, setup);
  if (result == usb_status::kSuccess) {
    result = handle_set_report(*device, setup, data);
  }
  log("out " + (device ? device->name : "?") + " " + setup_text(setup) + " " + bytes_text(data) +
          " " + std::to_string(timeout_ms) + "ms",
      result);
  return result;
}

int FakeUsb::control_in(UsbHandle handle, const ControlSetup& setup, std::span<std::uint8_t> data,
                        unsigned timeout_ms) {
  FakeUsbDevice* device = device_of(handle);
  int result = device == nullptr ? usb_status::kInvalidParam : transfer_status(*device, setup);
  if (result == usb_status::kSuccess) {
    result = handle_get_report(*device, setup, data);
  }
  log("in " + (device ? device->name : "?") + " " + setup_text(setup) + " len " +
          std::to_string(data.size()) + " " + std::to_string(timeout_ms) + "ms",
      result);
  return result;
}

void FakeUsb::close(UsbHandle handle) {
  FakeUsbDevice* device = device_of(handle);
  if (device != nullptr) {
    device->closed_while_claimed = device->closed_while_claimed || device->claimed;
    --device->open_handles;
    handles_.erase(handle.id);
  }
  log("close " + (device ? device->name : "?"), usb_status::kSuccess);
}

}  // namespace horizon::drivers::usb_hid::fakes
