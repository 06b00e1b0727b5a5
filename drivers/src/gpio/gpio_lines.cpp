#include "gpio_lines.hpp"

#include <optional>

namespace horizon::drivers::gpio_detail {

namespace {

bool names_a_path(const std::string& spec) {
  return spec.find('/') != std::string::npos;
}

// Errors with which open() says "there is no GPIO chip here".
bool means_absent(const std::system_error& error) {
  const std::error_code code = error.code();
  return code == std::errc::no_such_file_or_directory || code == std::errc::no_such_device ||
         code == std::errc::no_such_device_or_address ||
         code == std::errc::inappropriate_io_control_operation;
}

bool means_denied(const std::system_error& error) {
  const std::error_code code = error.code();
  return code == std::errc::permission_denied || code == std::errc::operation_not_permitted;
}

HardwareFault open_fault(const std::system_error& error, const std::string& path) {
  if (means_denied(error)) {
    return HardwareFault(FaultCode::IoError,
                         "cannot open GPIO chip " + path +
                             ": permission denied; run horizond as a member of the group that "
                             "owns " +
                             path + " (usually 'gpio')");
  }
  return HardwareFault(FaultCode::IoError,
                       "cannot open GPIO chip " + path + ": " + error.code().message());
}

std::string chip_summary(const GpioChipInfo& info) {
  return info.name + " '" + info.label + "' (" + std::to_string(info.num_lines) + " lines)";
}

// "chips present: gpiochip0 'pinctrl-bcm2711' (58 lines), ..." for messages.
std::string chips_present(GpioChipPort& port) {
  std::string listed;
  for (const std::string& path : port.chip_paths()) {
    listed += listed.empty() ? "" : ", ";
    try {
      listed += chip_summary(port.open_chip(path)->info());
    } catch (const std::system_error& error) {
      listed += path + " (cannot open: " + error.code().message() + ")";
    }
  }
  if (listed.empty()) {
    return "no GPIO chips are present (no /dev/gpiochip*): check this is the bench computer "
           "and that its GPIO driver is loaded";
  }
  return "chips present: " + listed;
}

OpenedChip open_by_path(GpioChipPort& port, const std::string& path) {
  try {
    OpenedChip opened{port.open_chip(path), {}, path};
    opened.info = opened.chip->info();
    return opened;
  } catch (const std::system_error& error) {
    if (means_absent(error)) {
      const std::string problem = error.code() == std::errc::no_such_file_or_directory
                                      ? " does not exist; "
                                      : " is not a GPIO chip (" + error.code().message() + "); ";
      throw HardwareFault(FaultCode::DeviceNotFound,
                          "GPIO chip " + path + problem + chips_present(port));
    }
    throw open_fault(error, path);
  }
}

std::string base_name(const std::string& path) {
  return path.substr(path.rfind('/') + 1);
}

// Name first: a label is only a fallback, and two chips with the same label
// (identical expander boards) would make the choice a guess.
OpenedChip open_by_name_or_label(GpioChipPort& port, const std::string& spec) {
  std::optional<OpenedChip> labelled;
  for (const std::string& path : port.chip_paths()) {
    OpenedChip candidate{nullptr, {}, path};
    try {
      candidate.chip = port.open_chip(path);
      candidate.info = candidate.chip->info();
    } catch (const std::system_error& error) {
      if (base_name(path) == spec) {
        throw open_fault(error, path);
      }
      continue;  // listed in the message below if nothing matches
    }
    if (candidate.info.name == spec) {
      return candidate;
    }
    if (candidate.info.label == spec && labelled) {
      throw HardwareFault(FaultCode::DeviceNotFound,
                          "two GPIO chips are labelled '" + spec + "' (" + labelled->info.name +
                              " and " + candidate.info.name +
                              "): name the chip by its name or path instead");
    }
    if (candidate.info.label == spec) {
      labelled = std::move(candidate);
    }
  }
  if (labelled) {
    return std::move(*labelled);
  }
  throw HardwareFault(FaultCode::DeviceNotFound,
                      "no GPIO chip is named or labelled '" + spec + "'; " + chips_present(port));
}

HardwareFault busy_fault(const std::string& chip_name, unsigned offset, const std::string& consumer,
                         const std::string& role) {
  const std::string holder =
      consumer.empty() ? "the kernel or another program (no consumer name)" : "'" + consumer + "'";
  return HardwareFault(FaultCode::DeviceBusy,
                       "line " + std::to_string(offset) + " of " + chip_name +
                           " is already used by " + holder + " (wanted for " + role +
                           "); stop whatever holds it or choose another line");
}

void check_line_exists(const OpenedChip& chip, unsigned offset, const std::string& role) {
  if (offset < chip.info.num_lines) {
    return;
  }
  const unsigned count = chip.info.num_lines;
  const std::string valid = count == 0 ? "the chip has no lines"
                                       : "the chip has " + std::to_string(count) +
                                             " lines, offsets 0 to " + std::to_string(count - 1);
  throw HardwareFault(FaultCode::DeviceNotFound, "line " + std::to_string(offset) +
                                                     " of GPIO chip " + chip_summary(chip.info) +
                                                     " does not exist (wanted for " + role +
                                                     "): " + valid);
}

// The first requested line another consumer holds, if any.
std::optional<std::size_t> first_used_line(OpenedChip& chip, const GpioLineRequestConfig& config,
                                           GpioLineInfo& holder) {
  for (std::size_t i = 0; i < config.offsets.size(); ++i) {
    holder = chip.chip->line_info(config.offsets[i]);
    if (holder.used) {
      return i;
    }
  }
  return std::nullopt;
}

// The same, after a failed request: a second failure must not hide the first.
std::optional<std::size_t> first_used_line_if_known(OpenedChip& chip,
                                                    const GpioLineRequestConfig& config,
                                                    GpioLineInfo& holder) {
  try {
    return first_used_line(chip, config, holder);
  } catch (const std::system_error&) {
    return std::nullopt;
  }
}

const char* direction_name(GpioDirection direction) {
  return direction == GpioDirection::Output ? "outputs" : "inputs";
}

}  // namespace

OpenedChip open_chip(GpioChipPort& port, const std::string& spec) {
  return names_a_path(spec) ? open_by_path(port, spec) : open_by_name_or_label(port, spec);
}

std::unique_ptr<GpioLineRequest> request_lines(OpenedChip& chip,
                                               const GpioLineRequestConfig& config,
                                               const LineRole& role) {
  const std::string what = "lines " + join_offsets(config.offsets) + " of " + chip.info.name +
                           " as " + direction_name(config.direction);
  for (std::size_t i = 0; i < config.offsets.size(); ++i) {
    check_line_exists(chip, config.offsets[i], role(i));
  }
  GpioLineInfo holder;
  try {
    if (const auto used = first_used_line(chip, config, holder)) {
      throw busy_fault(chip.info.name, config.offsets[*used], holder.consumer, role(*used));
    }
    return chip.chip->request_lines(config);
  } catch (const std::system_error& error) {
    // Another program may have taken a line between the check and the request.
    if (error.code() == std::errc::device_or_resource_busy) {
      const auto used = first_used_line_if_known(chip, config, holder);
      if (used) {
        throw busy_fault(chip.info.name, config.offsets[*used], holder.consumer, role(*used));
      }
      throw HardwareFault(FaultCode::DeviceBusy, "cannot request " + what + ": a line is busy (" +
                                                     error.code().message() + ")");
    }
    throw HardwareFault(FaultCode::IoError,
                        "cannot request " + what + ": " + error.code().message());
  }
}

HardwareFault line_fault(const std::system_error& error, const std::string& chip_name,
                         const std::string& action) {
  if (means_absent(error)) {
    return HardwareFault(FaultCode::DeviceGone,
                         "GPIO chip " + chip_name + " has gone while " + action + " (" +
                             error.code().message() +
                             "); check the GPIO board's connection and restart horizond");
  }
  return HardwareFault(FaultCode::IoError, "GPIO chip " + chip_name + " failed while " + action +
                                               ": " + error.code().message());
}

std::string join_offsets(const std::vector<unsigned>& offsets) {
  std::string joined;
  for (const unsigned offset : offsets) {
    joined += (joined.empty() ? "" : ", ") + std::to_string(offset);
  }
  return joined;
}

}  // namespace horizon::drivers::gpio_detail

#if HORIZON_GPIOD_MAJOR != 1 && HORIZON_GPIOD_MAJOR != 2
#error "HORIZON_GPIOD_MAJOR must be 1 or 2 (the libgpiod major version)"
#endif
