#pragma once

// The daemon's server-sent events (GET /events, docs/api.md "Events"): a
// parser for the text/event-stream framing, and a stream that reads them on a
// thread of its own so the command can answer prompts and cancel meanwhile.

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "horizon/client/daemon_client.hpp"

namespace httplib {
class Client;
}

namespace horizon::client {

struct ServerEvent {
  std::optional<std::uint64_t> id;  // the daemon numbers every event
  std::string type = "message";
  nlohmann::json data;  // the data lines parsed as JSON (a string when they are not JSON)
};

// Feeds bytes as they arrive (chunks split anywhere), returns complete events.
// Comments (": keep-alive") and unknown fields are skipped.
class SseParser {
 public:
  std::vector<ServerEvent> feed(std::string_view bytes);

 private:
  void take_line(std::string_view line, std::vector<ServerEvent>& complete);

  std::string partial_line_;
  ServerEvent event_;
  std::string data_;
  bool has_data_ = false;
};

// Follows GET /events on its own thread. The first request asks for the events
// after `after` (none: only new ones); after a dropped connection it asks again
// from the last id it saw, so no event is lost or repeated.
class EventStream {
 public:
  // After a dropped stream, it is asked for again for `give_up_after` before
  // the daemon counts as gone.
  EventStream(Endpoint endpoint, std::optional<std::uint64_t> after,
              std::chrono::milliseconds give_up_after = std::chrono::seconds(5));
  ~EventStream();  // stops and joins
  EventStream(const EventStream&) = delete;
  EventStream& operator=(const EventStream&) = delete;

  // True once the daemon answered the first request with the stream's headers:
  // from then on every new event reaches next(). False on a refusal, when
  // nothing answers, or after `timeout`; failure() says why.
  bool wait_connected(std::chrono::milliseconds timeout);
  // The next event, waiting up to `timeout`.
  std::optional<ServerEvent> next(std::chrono::milliseconds timeout);
  // Why the stream ended for good (refused, or the daemon gone); nullopt while it runs.
  std::optional<std::string> failure() const;
  // How often the stream was reopened after its first connection: events
  // may have been lost in between if the daemon restarted.
  std::uint64_t reconnects() const;
  void stop();

 private:
  enum class Outcome { Stop, StreamEnded, NoStream };
  void run();
  Outcome follow_once();  // one GET /events
  std::string events_path() const;
  void fail(std::string why);

  Endpoint endpoint_;
  int max_reconnects_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<ServerEvent> queue_;
  std::optional<std::uint64_t> last_id_;
  bool connected_ = false;
  std::uint64_t reconnects_ = 0;
  bool refused_ = false;  // the last attempt found nobody listening
  bool stopping_ = false;
  std::optional<std::string> failure_;
  httplib::Client* current_http_ = nullptr;  // the request in flight, for stop()
  std::thread thread_;
};

}  // namespace horizon::client
