#include "horizon/daemon/event_bus.hpp"

namespace horizon::daemon {

EventBus::EventBus(std::size_t history) : history_(std::max<std::size_t>(history, 1)) {}

std::uint64_t EventBus::publish(std::string type, nlohmann::json data) {
  std::uint64_t sequence = 0;
  {
    const std::lock_guard lock(mutex_);
    sequence = ++last_;
    events_.push_back(
        {sequence, std::move(type), std::move(data), std::chrono::system_clock::now()});
    while (events_.size() > history_) {
      events_.pop_front();
    }
  }
  published_.notify_all();
  return sequence;
}

EventBus::Batch EventBus::collect(std::uint64_t after) const {
  Batch batch;
  batch.closed = closed_;
  if (!events_.empty() && events_.front().sequence > after + 1) {
    batch.missed = events_.front().sequence - after - 1;
  }
  for (const Event& event : events_) {
    if (event.sequence > after) {
      batch.events.push_back(event);
    }
  }
  return batch;
}

EventBus::Batch EventBus::wait_after(std::uint64_t after, std::chrono::milliseconds timeout,
                                     std::stop_token stop) const {
  std::unique_lock lock(mutex_);
  published_.wait_for(lock, stop, timeout, [&] { return closed_ || last_ > after; });
  return collect(after);
}

std::uint64_t EventBus::last_sequence() const {
  const std::lock_guard lock(mutex_);
  return last_;
}

void EventBus::close() {
  {
    const std::lock_guard lock(mutex_);
    closed_ = true;
  }
  published_.notify_all();
}

std::string to_sse(const Event& event) {
  // json::dump escapes newlines, so the data is one SSE line.
  return "id: " + std::to_string(event.sequence) + "\nevent: " + event.type +
         "\ndata: " + event.data.dump() + "\n\n";
}

}  // namespace horizon::daemon
