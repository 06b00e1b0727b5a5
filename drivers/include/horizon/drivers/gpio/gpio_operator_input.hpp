#pragma once

// The "continue" button (or foot pedal) and the optional door interlock on GPIO
// input lines, debounced in software by polling.

#include <chrono>
#include <memory>
#include <mutex>
#include <string>

#include "horizon/config/rig_config.hpp"
#include "horizon/drivers/gpio/gpio_port.hpp"
#include "horizon/drivers/operator_input.hpp"

namespace horizon::drivers {

// Time as the operator input sees it, so tests can play bounce scripts on a
// virtual clock instead of waiting for them.
class PollClock {
 public:
  virtual ~PollClock() = default;
  virtual std::chrono::steady_clock::time_point now() = 0;
  virtual void sleep_for(std::chrono::milliseconds duration) = 0;
};

// The real clock: std::chrono::steady_clock and std::this_thread::sleep_for.
PollClock& steady_poll_clock();

class GpioOperatorInput final : public OperatorInput {
 public:
  // How often the lines are sampled while waiting; also bounds how late a
  // cancellation is noticed.
  static constexpr std::chrono::milliseconds kPollInterval{2};

  // Requests the continue line (and the interlock line, when configured) as
  // inputs with consumer "horizond". `port` is only used here; `clock` must
  // outlive this object. Throws HardwareFault like GpioRelayBank.
  GpioOperatorInput(GpioChipPort& port, const config::GpioOperatorInput& config,
                    PollClock& clock = steady_poll_clock());
  ~GpioOperatorInput() override;

  GpioOperatorInput(const GpioOperatorInput&) = delete;
  GpioOperatorInput& operator=(const GpioOperatorInput&) = delete;

  // A press counts once its level has been stable for debounce_ms, after a
  // release that was stable as long; so a press held when the call starts
  // counts only after it is released and pressed again.
  OperatorAnswer wait_for_continue(std::chrono::milliseconds timeout,
                                   std::stop_token cancel) override;
  // The interlock line's logical level: active means the door is closed.
  std::optional<bool> interlock_closed() override;
  std::string describe() const override;

 private:
  std::vector<bool> read_lines(const char* purpose);

  config::GpioOperatorInput config_;
  PollClock& clock_;
  std::string chip_name_;
  std::string description_;
  std::string lines_read_;  // "lines 17, 27", for messages
  std::mutex mutex_;        // the lamp guard reads the interlock while a wait polls
  std::unique_ptr<GpioChip> chip_;
  std::unique_ptr<GpioLineRequest> lines_;  // [continue, interlock?]; destroyed before chip_
};

}  // namespace horizon::drivers
