// The UsbBus seam on libusb-1.0: the only file of the backend that calls libusb.

#include <libusb.h>

#include <array>
#include <map>

#include "horizon/drivers/hardware_fault.hpp"
#include "horizon/drivers/usb_hid/usb_bus.hpp"

namespace horizon::drivers::usb_hid {

static_assert(usb_status::kIo == LIBUSB_ERROR_IO && usb_status::kAccess == LIBUSB_ERROR_ACCESS &&
                  usb_status::kNoDevice == LIBUSB_ERROR_NO_DEVICE &&
                  usb_status::kNotFound == LIBUSB_ERROR_NOT_FOUND &&
                  usb_status::kBusy == LIBUSB_ERROR_BUSY &&
                  usb_status::kTimeout == LIBUSB_ERROR_TIMEOUT &&
                  usb_status::kOverflow == LIBUSB_ERROR_OVERFLOW &&
                  usb_status::kPipe == LIBUSB_ERROR_PIPE &&
                  usb_status::kInterrupted == LIBUSB_ERROR_INTERRUPTED &&
                  usb_status::kNoMem == LIBUSB_ERROR_NO_MEM &&
                  usb_status::kNotSupported == LIBUSB_ERROR_NOT_SUPPORTED &&
                  usb_status::kInvalidParam == LIBUSB_ERROR_INVALID_PARAM &&
                  usb_status::kOther == LIBUSB_ERROR_OTHER,
              "the seam's status codes are libusb's");

namespace {

// The deepest USB topology is 7 tiers (USB 3.0 spec, section 4.8).
constexpr int kMaxPortDepth = 7;

UsbDeviceInfo describe_device(libusb_device* device, const libusb_device_descriptor& descriptor,
                              std::size_t device_index) {
  UsbDeviceInfo info;
  info.vendor_id = descriptor.idVendor;
  info.product_id = descriptor.idProduct;
  info.manufacturer_index = descriptor.iManufacturer;
  info.product_index = descriptor.iProduct;
  info.bus = libusb_get_bus_number(device);
  std::array<std::uint8_t, kMaxPortDepth> ports{};
  const int depth = libusb_get_port_numbers(device, ports.data(), kMaxPortDepth);
  info.ports.assign(ports.begin(), ports.begin() + std::max(depth, 0));
  info.device_index = device_index;
  return info;
}

class LibusbBus final : public UsbBus {
 public:
  LibusbBus() {
    const int status = libusb_init(&context_);
    if (status != LIBUSB_SUCCESS) {
      throw HardwareFault(FaultCode::DeviceNotFound,
                          "no USB relay board can be found: libusb could not start (" +
                              usb_status_name(status) +
                              "); check that this system (or container) can see /dev/bus/usb");
    }
  }

  ~LibusbBus() override {
    for (const auto& [id, handle] : handles_) {
      libusb_close(handle);
    }
    forget_devices();
    libusb_exit(context_);
  }

  LibusbBus(const LibusbBus&) = delete;
  LibusbBus& operator=(const LibusbBus&) = delete;

  int find_devices(std::uint16_t vendor_id, std::uint16_t product_id,
                   std::vector<UsbDeviceInfo>& found) override {
    found.clear();
    forget_devices();
    libusb_device** list = nullptr;
    const ssize_t count = libusb_get_device_list(context_, &list);
    if (count < 0) {
      return static_cast<int>(count);
    }
    for (ssize_t i = 0; i < count; ++i) {
      libusb_device_descriptor descriptor{};
      if (libusb_get_device_descriptor(list[i], &descriptor) != LIBUSB_SUCCESS ||
          descriptor.idVendor != vendor_id || descriptor.idProduct != product_id) {
        continue;
      }
      found.push_back(describe_device(list[i], descriptor, devices_.size()));
      devices_.push_back(libusb_ref_device(list[i]));
    }
    libusb_free_device_list(list, 1);
    return LIBUSB_SUCCESS;
  }

  int open(const UsbDeviceInfo& device, UsbHandle& handle) override {
    if (device.device_index >= devices_.size()) {
      return LIBUSB_ERROR_NOT_FOUND;
    }
    libusb_device_handle* opened = nullptr;
    const int status = libusb_open(devices_[device.device_index], &opened);
    if (status == LIBUSB_SUCCESS) {
      handle = UsbHandle{next_id_++};
      handles_[handle.id] = opened;
    }
    return status;
  }

  int read_string(UsbHandle handle, std::uint8_t index, std::string& text) override {
    text.clear();
    libusb_device_handle* opened = find(handle);
    if (opened == nullptr) {
      return LIBUSB_ERROR_INVALID_PARAM;
    }
    if (index == 0) {
      return LIBUSB_ERROR_NOT_FOUND;  // the descriptor has no such string
    }
    std::array<unsigned char, 256> buffer{};
    const int length = libusb_get_string_descriptor_ascii(opened, index, buffer.data(),
                                                          static_cast<int>(buffer.size()));
    if (length < 0) {
      return length;
    }
    text.assign(buffer.begin(), buffer.begin() + length);
    return LIBUSB_SUCCESS;
  }

  int set_auto_detach_kernel_driver(UsbHandle handle, bool enable) override {
    libusb_device_handle* opened = find(handle);
    return opened == nullptr ? LIBUSB_ERROR_INVALID_PARAM
                             : libusb_set_auto_detach_kernel_driver(opened, enable ? 1 : 0);
  }

  int claim_interface(UsbHandle handle, int interface_number) override {
    libusb_device_handle* opened = find(handle);
    return opened == nullptr ? LIBUSB_ERROR_INVALID_PARAM
                             : libusb_claim_interface(opened, interface_number);
  }

  int release_interface(UsbHandle handle, int interface_number) override {
    libusb_device_handle* opened = find(handle);
    return opened == nullptr ? LIBUSB_ERROR_INVALID_PARAM
                             : libusb_release_interface(opened, interface_number);
  }

  int control_out(UsbHandle handle, const ControlSetup& setup, std::span<const std::uint8_t> data,
                  unsigned timeout_ms) override {
    // libusb takes a non-const buffer for both directions; an OUT transfer only reads it.
    return transfer(handle, setup, const_cast<std::uint8_t*>(data.data()), data.size(), timeout_ms);
  }

  int control_in(UsbHandle handle, const ControlSetup& setup, std::span<std::uint8_t> data,
                 unsigned timeout_ms) override {
    return transfer(handle, setup, data.data(), data.size(), timeout_ms);
  }

  void close(UsbHandle handle) override {
    const auto found = handles_.find(handle.id);
    if (found != handles_.end()) {
      libusb_close(found->second);
      handles_.erase(found);
    }
  }

 private:
  libusb_device_handle* find(UsbHandle handle) const {
    const auto found = handles_.find(handle.id);
    return found == handles_.end() ? nullptr : found->second;
  }

  int transfer(UsbHandle handle, const ControlSetup& setup, std::uint8_t* data, std::size_t size,
               unsigned timeout_ms) {
    libusb_device_handle* opened = find(handle);
    if (opened == nullptr || size > 0xFFFF) {
      return LIBUSB_ERROR_INVALID_PARAM;
    }
    return libusb_control_transfer(opened, setup.request_type, setup.request, setup.value,
                                   setup.index, data, static_cast<std::uint16_t>(size), timeout_ms);
  }

  void forget_devices() {
    for (libusb_device* device : devices_) {
      libusb_unref_device(device);
    }
    devices_.clear();
  }

  libusb_context* context_ = nullptr;
  std::vector<libusb_device*> devices_;  // the last listing, referenced until the next
  std::map<int, libusb_device_handle*> handles_;
  int next_id_ = 1;
};

}  // namespace

std::unique_ptr<UsbBus> make_libusb_bus() {
  return std::make_unique<LibusbBus>();
}

}  // namespace horizon::drivers::usb_hid
