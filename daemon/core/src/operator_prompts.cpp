#include "horizon/daemon/operator_prompts.hpp"

#include <algorithm>
#include <thread>

namespace horizon::daemon {

namespace {

const char* outcome_name(PromptOutcome outcome) {
  switch (outcome) {
    case PromptOutcome::Continue:
      return "continue";
    case PromptOutcome::Cancelled:
      return "cancelled";
    case PromptOutcome::TimedOut:
      return "timed_out";
  }
  return "unknown";
}

}  // namespace

OperatorPrompts::OperatorPrompts(EventBus& events, drivers::OperatorInput* button)
    : events_(events), button_(button) {}

PromptOutcome OperatorPrompts::ask(const std::string& kind, const std::string& message,
                                   std::chrono::milliseconds timeout, std::stop_token stop,
                                   const PromptTick& tick) {
  Prompt prompt;
  {
    const std::lock_guard lock(mutex_);
    prompt = {next_id_++, kind, message};
    pending_ = prompt;
  }
  events_.publish("prompt", {{"id", prompt.id}, {"kind", kind}, {"message", message}});
  const PromptOutcome outcome = wait(prompt.id, timeout, std::move(stop), tick);
  {
    const std::lock_guard lock(mutex_);
    pending_.reset();
  }
  events_.publish("prompt_closed",
                  {{"id", prompt.id}, {"kind", kind}, {"outcome", outcome_name(outcome)}});
  return outcome;
}

PromptOutcome OperatorPrompts::wait(std::uint64_t id, std::chrono::milliseconds timeout,
                                    std::stop_token stop, const PromptTick& tick) {
  // The button is read by its own thread, stopped as soon as the prompt ends.
  std::jthread button_reader;
  if (button_ != nullptr) {
    button_reader = std::jthread([this, id, timeout](std::stop_token done) {
      if (button_->wait_for_continue(timeout, done) == drivers::OperatorAnswer::Continue) {
        answer(id);
      }
    });
  }
  using Clock = std::chrono::steady_clock;
  const Clock::time_point deadline = Clock::now() + timeout;
  std::unique_lock lock(mutex_);
  bool answered = false;
  for (;;) {
    const Clock::time_point until =
        tick.call ? std::min(deadline, Clock::now() + tick.interval) : deadline;
    answered = changed_.wait_until(lock, stop, until, [&] { return answered_ == id; });
    if (answered || stop.stop_requested() || Clock::now() >= deadline) {
      break;
    }
    lock.unlock();
    tick.call();
    lock.lock();
  }
  lock.unlock();
  button_reader.request_stop();
  if (answered) {
    return PromptOutcome::Continue;
  }
  return stop.stop_requested() ? PromptOutcome::Cancelled : PromptOutcome::TimedOut;
}

bool OperatorPrompts::answer(std::optional<std::uint64_t> prompt_id) {
  {
    const std::lock_guard lock(mutex_);
    if (!pending_ || (prompt_id && *prompt_id != pending_->id) || answered_ == pending_->id) {
      return false;
    }
    answered_ = pending_->id;
  }
  changed_.notify_all();
  return true;
}

std::optional<Prompt> OperatorPrompts::pending() const {
  const std::lock_guard lock(mutex_);
  return pending_;
}

}  // namespace horizon::daemon
