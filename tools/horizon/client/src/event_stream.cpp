#include "horizon/client/event_stream.hpp"

#include <algorithm>
#include <chrono>

#include "http.hpp"

namespace horizon::client {
namespace {

// The daemon sends a keep-alive comment every 10 s; three missed in a row
// mean the connection is dead, and the stream reconnects.
constexpr int kStreamReadTimeoutS = 35;
// A dropped stream is asked for again this often (a restart of horizond by
// systemd takes longer than the default give-up time, and the job did not
// survive it anyway).
constexpr auto kReconnectPause = std::chrono::milliseconds(250);

}  // namespace

EventStream::EventStream(Endpoint endpoint, std::optional<std::uint64_t> after,
                         std::chrono::milliseconds give_up_after)
    : endpoint_(std::move(endpoint)),
      max_reconnects_(std::max(1, static_cast<int>(give_up_after / kReconnectPause))),
      last_id_(after) {
  thread_ = std::thread([this] { run(); });
}

EventStream::~EventStream() {
  stop();
  if (thread_.joinable())
    thread_.join();
}

void EventStream::stop() {
  std::lock_guard lock(mutex_);
  stopping_ = true;
  // Shuts the socket down, which wakes the reading thread at once.
  if (current_http_ != nullptr)
    current_http_->stop();
  changed_.notify_all();
}

bool EventStream::wait_connected(std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  changed_.wait_for(lock, timeout, [this] { return connected_ || failure_ || stopping_; });
  if (!connected_ && !failure_) {
    failure_ = "horizond at " + endpoint_.url + " did not open its event stream (GET /events)";
  }
  return connected_;
}

std::optional<ServerEvent> EventStream::next(std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  changed_.wait_for(lock, timeout, [this] { return !queue_.empty() || failure_ || stopping_; });
  if (queue_.empty())
    return std::nullopt;
  ServerEvent event = std::move(queue_.front());
  queue_.pop_front();
  return event;
}

std::optional<std::string> EventStream::failure() const {
  std::lock_guard lock(mutex_);
  // Events already received still count: report the end only once they are read.
  if (!queue_.empty())
    return std::nullopt;
  return failure_;
}

std::uint64_t EventStream::reconnects() const {
  std::lock_guard lock(mutex_);
  return reconnects_;
}

void EventStream::fail(std::string why) {
  std::lock_guard lock(mutex_);
  if (!failure_)
    failure_ = std::move(why);
  changed_.notify_all();
}

std::string EventStream::events_path() const {
  std::lock_guard lock(mutex_);
  return last_id_ ? "/events?after=" + std::to_string(*last_id_) : std::string("/events");
}

void EventStream::run() {
  int attempts_without_stream = 0;
  while (true) {
    const Outcome outcome = follow_once();
    std::unique_lock lock(mutex_);
    if (outcome == Outcome::Stop || stopping_ || failure_)
      return;
    attempts_without_stream = outcome == Outcome::StreamEnded ? 0 : attempts_without_stream + 1;
    if (attempts_without_stream >= max_reconnects_) {
      lock.unlock();
      fail(refused_ ? "horizond at " + endpoint_.url +
                          " stopped while the job ran (nothing answers there)"
                    : "lost the event stream of horizond at " + endpoint_.url +
                          "; the job may still be running: see `horizon status`");
      return;
    }
    changed_.wait_for(lock, kReconnectPause, [this] { return stopping_; });
  }
}

EventStream::Outcome EventStream::follow_once() {
  std::unique_ptr<httplib::Client> http;
  try {
    http = detail::open_http(endpoint_, kStreamReadTimeoutS);
  } catch (const ClientError& error) {
    fail(error.what());
    return Outcome::Stop;
  }
  const std::string path = events_path();
  {
    std::lock_guard lock(mutex_);
    if (stopping_)
      return Outcome::Stop;
    current_http_ = http.get();
  }
  int status = 0;
  bool delivered = false;
  std::string error_body;
  SseParser parser;
  const auto on_headers = [&](const httplib::Response& response) {
    status = response.status;
    if (status == 200) {
      std::lock_guard lock(mutex_);
      if (connected_)
        ++reconnects_;
      connected_ = true;
      changed_.notify_all();
    }
    return true;
  };
  const auto on_bytes = [&](const char* data, std::size_t length) {
    if (status != 200) {
      error_body.append(data, length);
      return true;
    }
    std::vector<ServerEvent> events = parser.feed(std::string_view(data, length));
    std::lock_guard lock(mutex_);
    for (ServerEvent& event : events) {
      if (event.id)
        last_id_ = event.id;
      queue_.push_back(std::move(event));
      delivered = true;
    }
    if (!events.empty())
      changed_.notify_all();
    return !stopping_;
  };
  const httplib::Result result =
      http->Get(path, httplib::Headers{{"Accept", "text/event-stream"}}, on_headers, on_bytes);
  bool ever_connected = false;
  {
    std::lock_guard lock(mutex_);
    current_http_ = nullptr;
    if (stopping_)
      return Outcome::Stop;
    ever_connected = connected_;
  }
  if (status != 0 && status != 200) {
    try {
      detail::throw_api_failure(status, error_body);
    } catch (const ApiFailure& refusal) {
      fail(std::string("horizond refused its event stream: ") + refusal.what());
    }
    return Outcome::Stop;
  }
  if (!result && !ever_connected && !delivered) {
    // The very first request found nobody: the daemon is not there at all.
    try {
      detail::throw_transport_error(endpoint_, result.error());
    } catch (const ClientError& error) {
      fail(error.what());
    }
    return Outcome::Stop;
  }
  // The stream ended or broke: ask again from the last id.
  {
    std::lock_guard lock(mutex_);
    refused_ = !result && (result.error() == httplib::Error::Connection ||
                           result.error() == httplib::Error::ConnectionTimeout);
  }
  return status == 200 ? Outcome::StreamEnded : Outcome::NoStream;
}

}  // namespace horizon::client
