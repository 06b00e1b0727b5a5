#pragma once

// A relay bank for tests of what sits above RelayBank (the lamp guard): it
// forwards to a sim bank the test keeps hold of, so the switching log and the
// contacts can be read after the owner is gone, and it fails on demand the way
// boards do: a write that went through but whose reply was lost, or a board
// that refuses to switch off for a while.

#include <atomic>
#include <memory>
#include <utility>

#include "horizon/drivers/hardware_fault.hpp"
#include "horizon/drivers/relay_bank.hpp"
#include "horizon/sim/sim_relay_bank.hpp"

namespace horizon::drivers::fakes {

class SharedRelayBank final : public RelayBank {
 public:
  explicit SharedRelayBank(std::shared_ptr<sim::SimRelayBank> bank) : bank_(std::move(bank)) {}

  // The next set(channel, true) switches the relay, then throws IoError.
  void fail_after_switching_on(int channel) { fail_on_channel_ = channel; }
  // The next `times` calls of all_off() throw IoError without switching.
  void fail_all_off(int times) { all_off_failures_ = times; }
  int all_off_calls() const { return all_off_calls_; }

  int channel_count() const override { return bank_->channel_count(); }

  void set(int channel, bool on) override {
    bank_->set(channel, on);
    if (on && fail_on_channel_.exchange(-1) == channel) {
      throw HardwareFault(FaultCode::IoError, "fake relay board: no reply to the switch command");
    }
  }

  void all_off() override {
    ++all_off_calls_;
    if (all_off_failures_ > 0) {
      --all_off_failures_;
      throw HardwareFault(FaultCode::IoError, "fake relay board: all-off refused");
    }
    bank_->all_off();
  }

  std::optional<std::vector<bool>> read_back() override { return bank_->read_back(); }
  std::string describe() const override { return "shared " + bank_->describe(); }

 private:
  std::shared_ptr<sim::SimRelayBank> bank_;
  std::atomic<int> fail_on_channel_{-1};
  std::atomic<int> all_off_failures_{0};
  std::atomic<int> all_off_calls_{0};
};

}  // namespace horizon::drivers::fakes
