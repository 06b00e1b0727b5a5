#include "lamp_watch.hpp"

#include "daemon_process.hpp"

namespace horizon::integration {

using namespace std::chrono_literals;

LampWatch::LampWatch(std::filesystem::path state_file)
    : state_file_(std::move(state_file)),
      thread_([this](std::stop_token stop) { run(std::move(stop)); }) {}

LampWatch::~LampWatch() {
  thread_.request_stop();
}

void LampWatch::run(std::stop_token stop) {
  while (!stop.stop_requested()) {
    const std::vector<bool> contacts = relay_state(state_file_);
    const Clock::time_point now = Clock::now();
    {
      const std::lock_guard lock(mutex_);
      on_since_.resize(std::max(on_since_.size(), contacts.size()));
      bool all_off = true;
      for (std::size_t channel = 0; channel < contacts.size(); ++channel) {
        std::optional<Clock::time_point>& since = on_since_[channel];
        if (contacts[channel] && !since) {
          since = now;
        } else if (!contacts[channel] && since) {
          longest_ = std::max(longest_,
                              std::chrono::duration_cast<std::chrono::milliseconds>(now - *since));
          since.reset();
        }
        all_off = all_off && !contacts[channel];
      }
      if (all_off && !all_off_) {
        all_off_since_ = now;
      }
      all_off_ = all_off;
    }
    std::this_thread::sleep_for(1ms);
  }
}

std::chrono::milliseconds LampWatch::longest_on() const {
  const std::lock_guard lock(mutex_);
  std::chrono::milliseconds longest = longest_;
  const Clock::time_point now = Clock::now();
  for (const auto& since : on_since_) {
    if (since) {
      longest =
          std::max(longest, std::chrono::duration_cast<std::chrono::milliseconds>(now - *since));
    }
  }
  return longest;
}

std::optional<std::chrono::milliseconds> LampWatch::all_off_since(
    Clock::time_point since, std::chrono::milliseconds timeout) const {
  const Clock::time_point deadline = Clock::now() + timeout;
  for (;;) {
    {
      const std::lock_guard lock(mutex_);
      if (all_off_) {
        return all_off_since_ <= since
                   ? std::chrono::milliseconds(0)
                   : std::chrono::duration_cast<std::chrono::milliseconds>(all_off_since_ - since);
      }
    }
    if (Clock::now() > deadline) {
      return std::nullopt;
    }
    std::this_thread::sleep_for(1ms);
  }
}

}  // namespace horizon::integration
