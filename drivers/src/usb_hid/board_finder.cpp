#include "board_finder.hpp"

#include <utility>
#include <vector>

#include "dcttech_protocol.hpp"
#include "horizon/drivers/hardware_fault.hpp"

namespace horizon::drivers::usb_hid {

namespace {

// What the bus holds under the shared V-USB id, each entry with its location.
struct Survey {
  std::vector<FoundBoard> boards;
  std::vector<std::string> busy;        // boards another program has claimed
  std::vector<std::string> unopenable;  // devices we may not open (permissions)
  std::vector<std::string> unreadable;  // boards that did not answer their state report
  std::vector<std::string> others;      // other V-USB devices sharing the id
};

std::string in_quotes(const std::string& text) {
  return "\"" + text + "\"";
}

std::string joined(const std::vector<std::string>& items) {
  std::string text;
  for (const std::string& item : items) {
    text += (text.empty() ? "" : ", ") + item;
  }
  return text;
}

std::string failed(const UsbDeviceInfo& device, int status) {
  return usb_location(device) + " (" + usb_status_name(status) + ")";
}

// Claims the board and reads its serial from the state report.
void survey_board(BoardConnection connection, const std::string& product, int relay_count,
                  Survey& survey) {
  const UsbDeviceInfo& device = connection.device();
  if (const int status = connection.claim(); status != usb_status::kSuccess) {
    auto& list = status == usb_status::kBusy ? survey.busy : survey.unopenable;
    list.push_back(usb_location(device) + " (" + product + ", " + usb_status_name(status) + ")");
    return;
  }
  dcttech::Report report{};
  const int length = dcttech::read_state(connection.bus(), connection.handle(), report);
  if (length != static_cast<int>(dcttech::kReportSize)) {
    survey.unreadable.push_back(failed(device, length < 0 ? length : usb_status::kIo));
    return;
  }
  const dcttech::BoardState state = dcttech::parse_state(report);
  survey.boards.push_back(
      {std::move(connection), product, relay_count, state.serial, state.relays_on});
}

void survey_device(UsbBus& bus, const UsbDeviceInfo& device, Survey& survey) {
  UsbHandle handle;
  if (const int status = bus.open(device, handle); status != usb_status::kSuccess) {
    survey.unopenable.push_back(failed(device, status));
    return;
  }
  BoardConnection connection(bus, device, handle);
  std::string manufacturer;
  std::string product;
  bus.read_string(handle, device.manufacturer_index, manufacturer);
  bus.read_string(handle, device.product_index, product);
  const std::optional<int> relay_count = dcttech::relay_count_of_product(product);
  if (manufacturer != dcttech::kManufacturer || !relay_count) {
    survey.others.push_back(usb_location(device) + " (" + in_quotes(manufacturer) + " " +
                            in_quotes(product) + ")");
    return;
  }
  survey_board(std::move(connection), product, *relay_count, survey);
}

Survey survey_bus(UsbBus& bus) {
  std::vector<UsbDeviceInfo> devices;
  if (const int status = bus.find_devices(dcttech::kVendorId, dcttech::kProductId, devices);
      status != usb_status::kSuccess) {
    throw HardwareFault(FaultCode::IoError,
                        "could not list the USB devices to find the relay "
                        "board (" +
                            usb_status_name(status) + ")");
  }
  Survey survey;
  for (const UsbDeviceInfo& device : devices) {
    survey_device(bus, device, survey);
  }
  return survey;
}

std::string board_names(const Survey& survey) {
  std::vector<std::string> names;
  for (const FoundBoard& board : survey.boards) {
    names.push_back(board.serial + " (" + usb_location(board.connection.device()) + ")");
  }
  return joined(names);
}

// Why nothing fitted, beyond the boards themselves, for the technician to act on.
std::string survey_notes(const Survey& survey) {
  std::string notes;
  if (!survey.unopenable.empty()) {
    notes += "; could not open " + joined(survey.unopenable) +
             ": check that the udev rule lets horizond use 16c0:05df";
  }
  if (!survey.unreadable.empty()) {
    notes += "; no state report from " + joined(survey.unreadable) + ": replug that board";
  }
  if (!survey.others.empty()) {
    notes += "; skipped other V-USB devices with the same id: " + joined(survey.others);
  }
  return notes;
}

HardwareFault busy_fault(const Survey& survey, const std::string& wanted) {
  return HardwareFault(FaultCode::DeviceBusy,
                       "the USB relay board at " + joined(survey.busy) +
                           " is held by another program or driver, so " + wanted +
                           " could not be claimed; stop that program (another horizond, "
                           "usbrelay) and start again" +
                           survey_notes(survey));
}

HardwareFault not_found_fault(const Survey& survey, const config::UsbHidRelays& config) {
  if (config.serial.empty()) {
    return HardwareFault(FaultCode::DeviceNotFound,
                         "no dcttech USB relay board (16c0:05df, \"www.dcttech.com\", \"USBRelay" +
                             std::to_string(config.channels) +
                             "\") is on the USB bus; check the board's cable (`lsusb -d "
                             "16c0:05df` lists it when it is plugged in)" +
                             survey_notes(survey));
  }
  const std::string found =
      survey.boards.empty() ? "" : " (boards found: " + board_names(survey) + ")";
  return HardwareFault(FaultCode::DeviceNotFound,
                       "no USB relay board with serial " + config.serial + " is on the USB bus" +
                           found + "; check relays.usb-hid.serial, and the board's cable" +
                           survey_notes(survey));
}

FoundBoard with_relay_count_checked(FoundBoard board, const config::UsbHidRelays& config) {
  if (board.relay_count != config.channels) {
    throw HardwareFault(
        FaultCode::DeviceNotFound,
        "the USB relay board " + board.serial + " (" + usb_location(board.connection.device()) +
            ") is a " + board.product + " with " + std::to_string(board.relay_count) +
            " relays, but relays.usb-hid.channels says " + std::to_string(config.channels) +
            "; fit the right board or correct the config");
  }
  return board;
}

FoundBoard select_by_serial(Survey& survey, const config::UsbHidRelays& config) {
  for (FoundBoard& board : survey.boards) {
    if (board.serial == config.serial) {
      return with_relay_count_checked(std::move(board), config);
    }
  }
  if (!survey.busy.empty()) {
    throw busy_fault(survey, "it (it may be the board with serial " + config.serial + ")");
  }
  throw not_found_fault(survey, config);
}

FoundBoard select_the_only_one(Survey& survey, const config::UsbHidRelays& config) {
  const std::size_t present = survey.boards.size() + survey.busy.size();
  if (present > 1) {
    const std::string busy = survey.busy.empty() ? "" : ", in use: " + joined(survey.busy);
    throw HardwareFault(FaultCode::DeviceNotFound,
                        std::to_string(present) +
                            " USB relay boards are on the USB bus: " + board_names(survey) + busy +
                            "; set relays.usb-hid.serial to the one that switches the lamps");
  }
  if (!survey.busy.empty()) {
    throw busy_fault(survey, "it");
  }
  if (survey.boards.empty()) {
    throw not_found_fault(survey, config);
  }
  return with_relay_count_checked(std::move(survey.boards.front()), config);
}

}  // namespace

FoundBoard find_board(UsbBus& bus, const config::UsbHidRelays& config) {
  Survey survey = survey_bus(bus);
  return config.serial.empty() ? select_the_only_one(survey, config)
                               : select_by_serial(survey, config);
}

}  // namespace horizon::drivers::usb_hid
