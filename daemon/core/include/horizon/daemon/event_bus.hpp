#pragma once

// The daemon's progress, prompts and faults as a numbered stream of events:
// the sequencer publishes, each server-sent-events client reads from the last
// number it saw. A bounded history lets a client that reconnects catch up.

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <nlohmann/json.hpp>
#include <stop_token>
#include <string>
#include <vector>

namespace horizon::daemon {

struct Event {
  std::uint64_t sequence = 0;  // 1, 2, 3 ... in publication order
  std::string type;            // "state", "progress", "prompt", "warning", "fault", ...
  nlohmann::json data;
  std::chrono::system_clock::time_point time;
};

class EventBus {
 public:
  explicit EventBus(std::size_t history = 512);

  // Thread-safe; never blocks on slow readers.
  std::uint64_t publish(std::string type, nlohmann::json data);

  // The events after `after` still in the history, waiting up to `timeout`
  // (or until `stop`, or close()) for one when there is none yet. A reader
  // that fell behind the history gets what is left; `missed` says how many
  // events it lost.
  struct Batch {
    std::vector<Event> events;
    std::uint64_t missed = 0;
    bool closed = false;
  };
  Batch wait_after(std::uint64_t after, std::chrono::milliseconds timeout,
                   std::stop_token stop = {}) const;

  std::uint64_t last_sequence() const;
  // Wakes every reader; later waits return at once with closed = true.
  void close();

 private:
  Batch collect(std::uint64_t after) const;

  std::size_t history_;
  mutable std::mutex mutex_;
  mutable std::condition_variable_any published_;
  std::deque<Event> events_;
  std::uint64_t last_ = 0;
  bool closed_ = false;
};

// An event as one server-sent-events message ("id: N\nevent: TYPE\ndata: {...}\n\n").
std::string to_sse(const Event& event);

}  // namespace horizon::daemon
