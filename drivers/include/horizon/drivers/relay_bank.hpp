#pragma once

#include <optional>
#include <string>
#include <vector>

namespace horizon::drivers {

// A bank of relay channels switching the lamps. Channels are 0-based.
// Implementations throw HardwareFault when the device fails.
class RelayBank {
 public:
  virtual ~RelayBank() = default;

  virtual int channel_count() const = 0;
  virtual void set(int channel, bool on) = 0;
  virtual void all_off() = 0;
  // The state the hardware reports, where it can report one.
  virtual std::optional<std::vector<bool>> read_back() = 0;
  // One line for logs and hw-check, e.g. "sim relay bank (8 channels)".
  virtual std::string describe() const = 0;
};

}  // namespace horizon::drivers
