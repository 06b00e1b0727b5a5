#pragma once

// Lamp relays on GPIO lines: one line per relay channel, all on one chip.

#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "horizon/config/rig_config.hpp"
#include "horizon/drivers/gpio/gpio_port.hpp"
#include "horizon/drivers/relay_bank.hpp"

namespace horizon::drivers {

class GpioRelayBank final : public RelayBank {
 public:
  // Finds the chip (path, name or label), checks every line exists and is
  // free, then requests them all as outputs, off, with consumer "horizond".
  // `port` is only used here. Throws HardwareFault (DeviceNotFound,
  // DeviceBusy, IoError) naming the chip and the line.
  GpioRelayBank(GpioChipPort& port, const config::GpioRelays& config);
  // Switches every relay off, then releases the lines.
  ~GpioRelayBank() override;

  GpioRelayBank(const GpioRelayBank&) = delete;
  GpioRelayBank& operator=(const GpioRelayBank&) = delete;

  int channel_count() const override;
  void set(int channel, bool on) override;
  void all_off() override;
  std::optional<std::vector<bool>> read_back() override;
  std::string describe() const override;

 private:
  void drive(const std::vector<bool>& values, const std::string& action);

  config::GpioRelays config_;
  std::string chip_name_;
  std::string description_;
  std::unique_ptr<GpioChip> chip_;
  std::unique_ptr<GpioLineRequest> lines_;  // destroyed before chip_
  mutable std::mutex mutex_;                // the guard's timer thread switches too
  std::vector<bool> state_;                 // what we last drove, logical
};

}  // namespace horizon::drivers
