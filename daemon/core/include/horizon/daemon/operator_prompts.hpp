#pragma once

// A question to the operator ("place the white reference") that the sequencer
// waits on. It is answered by whichever comes first: the API (the CLI or the
// kiosk's browser), the bench's continue button, a timeout or a cancel.

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <stop_token>
#include <string>

#include "horizon/daemon/event_bus.hpp"
#include "horizon/drivers/operator_input.hpp"

namespace horizon::daemon {

struct Prompt {
  std::uint64_t id = 0;
  std::string kind;     // stable: "place_white_reference", "place_checkerboard", "place_target"
  std::string message;  // for the technician
};

enum class PromptOutcome { Continue, Cancelled, TimedOut };

// Called on the waiting thread every `interval` while a prompt waits, so the
// daemon's watchdog heartbeat keeps coming while the operator takes their time.
struct PromptTick {
  std::chrono::milliseconds interval{1000};
  std::function<void()> call;  // empty: no tick
};

class OperatorPrompts {
 public:
  // `button` may be null (no operator controls on the bench).
  OperatorPrompts(EventBus& events, drivers::OperatorInput* button);

  // Publishes a "prompt" event and blocks until the prompt is answered, `stop`
  // is requested or `timeout` passes; then publishes "prompt_closed".
  PromptOutcome ask(const std::string& kind, const std::string& message,
                    std::chrono::milliseconds timeout, std::stop_token stop,
                    const PromptTick& tick = {});

  // The API's answer. With an id it must be the pending prompt's, so a stale
  // browser tab cannot answer a newer question; false when nothing matched.
  bool answer(std::optional<std::uint64_t> prompt_id = std::nullopt);

  std::optional<Prompt> pending() const;

 private:
  PromptOutcome wait(std::uint64_t id, std::chrono::milliseconds timeout, std::stop_token stop,
                     const PromptTick& tick);

  EventBus& events_;
  drivers::OperatorInput* button_;
  mutable std::mutex mutex_;
  std::condition_variable_any changed_;
  std::optional<Prompt> pending_;
  std::uint64_t next_id_ = 1;
  std::uint64_t answered_ = 0;  // id of the last prompt answered
};

}  // namespace horizon::daemon
