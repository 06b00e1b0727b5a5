#pragma once

// A watch on the sim relay board from outside horizond, as a photodiode over
// each lamp would be: it polls the board's state file every millisecond and
// keeps when each lamp went on and off, whatever becomes of the daemon.

#include <chrono>
#include <filesystem>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

namespace horizon::integration {

class LampWatch {
 public:
  using Clock = std::chrono::steady_clock;

  explicit LampWatch(std::filesystem::path state_file);
  ~LampWatch();
  LampWatch(const LampWatch&) = delete;
  LampWatch& operator=(const LampWatch&) = delete;

  // The longest any lamp has been on so far (one on now counts until now).
  std::chrono::milliseconds longest_on() const;
  // Waits until every lamp reads off; how long after `since` that was (0 when
  // they were off already), nullopt when `timeout` passes first.
  std::optional<std::chrono::milliseconds> all_off_since(Clock::time_point since,
                                                         std::chrono::milliseconds timeout) const;

 private:
  void run(std::stop_token stop);

  std::filesystem::path state_file_;
  mutable std::mutex mutex_;                                // guards the three below
  std::vector<std::optional<Clock::time_point>> on_since_;  // per channel, while on
  std::chrono::milliseconds longest_{0};
  bool all_off_ = true;
  Clock::time_point all_off_since_{};  // when every lamp last went (or was first seen) off
  std::jthread thread_;
};

}  // namespace horizon::integration
