#pragma once

#include <chrono>
#include <optional>
#include <stop_token>
#include <string>

namespace horizon::drivers {

enum class OperatorAnswer {
  Continue,   // the operator pressed "continue" (button, pedal, or the sim)
  Cancelled,  // the stop token was triggered while waiting
  TimedOut,   // nobody answered within the timeout
};

// The bench's physical operator controls: a "continue" button or foot pedal and
// an optional door/interlock switch. Implementations throw HardwareFault when
// the device fails. Prompts answered through the API or the CLI do not pass
// through here; the daemon waits on both.
class OperatorInput {
 public:
  virtual ~OperatorInput() = default;

  // Blocks until the operator presses "continue" (a press that started before
  // the call does not count), the timeout passes, or `cancel` is requested.
  virtual OperatorAnswer wait_for_continue(std::chrono::milliseconds timeout,
                                           std::stop_token cancel) = 0;
  // true: closed (safe to light lamps); false: open; nullopt: no interlock fitted.
  virtual std::optional<bool> interlock_closed() = 0;
  virtual std::string describe() const = 0;
};

}  // namespace horizon::drivers
