#include "horizon/sim/sim_operator_input.hpp"

namespace horizon::sim {

SimOperatorInput::SimOperatorInput(std::optional<bool> interlock_closed)
    : interlock_(interlock_closed) {}

drivers::OperatorAnswer SimOperatorInput::wait_for_continue(std::chrono::milliseconds timeout,
                                                            std::stop_token cancel) {
  std::unique_lock lock(mutex_);
  if (answer_all_) {
    return drivers::OperatorAnswer::Continue;
  }
  const std::uint64_t before = presses_;
  const bool pressed =
      pressed_.wait_for(lock, cancel, timeout, [&] { return answer_all_ || presses_ != before; });
  if (pressed) {
    return drivers::OperatorAnswer::Continue;
  }
  return cancel.stop_requested() ? drivers::OperatorAnswer::Cancelled
                                 : drivers::OperatorAnswer::TimedOut;
}

std::optional<bool> SimOperatorInput::interlock_closed() {
  const std::lock_guard lock(mutex_);
  return interlock_;
}

std::string SimOperatorInput::describe() const {
  const std::lock_guard lock(mutex_);
  return std::string("sim operator controls (continue button") +
         (interlock_ ? ", door interlock)" : ", no interlock)");
}

void SimOperatorInput::press_continue() {
  {
    const std::lock_guard lock(mutex_);
    ++presses_;
  }
  pressed_.notify_all();
}

void SimOperatorInput::answer_every_prompt(bool yes) {
  {
    const std::lock_guard lock(mutex_);
    answer_all_ = yes;
  }
  pressed_.notify_all();
}

void SimOperatorInput::set_interlock(std::optional<bool> closed) {
  const std::lock_guard lock(mutex_);
  interlock_ = closed;
}

}  // namespace horizon::sim
