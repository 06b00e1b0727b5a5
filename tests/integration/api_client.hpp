#pragma once

// Talking to horizond as any client would: JSON requests over loopback
// HTTP, the server-sent events of GET /events, and the sim bench's controls.

#include <httplib.h>

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace horizon::integration {

struct Reply {
  int status = 0;  // 0: no answer (error says why)
  std::string body;
  nlohmann::json json;  // the body parsed, null when it is not JSON
  httplib::Headers headers;
  std::string error;
  std::string code() const;  // json["code"] of an error reply, "" otherwise
};

// One short-lived connection per request: httplib's client is not meant for
// several threads, and loopback connections are cheap.
class ApiClient {
 public:
  explicit ApiClient(int port, std::string token = "");

  Reply get(const std::string& path, const httplib::Headers& headers = {}) const;
  Reply post(const std::string& path, const nlohmann::json& body = nlohmann::json::object(),
             const httplib::Headers& headers = {}) const;
  Reply post_text(const std::string& path, const std::string& body,
                  const httplib::Headers& headers = {}) const;
  Reply del(const std::string& path, const httplib::Headers& headers = {}) const;

  int port() const { return port_; }

 private:
  httplib::Headers with_token(httplib::Headers headers) const;

  int port_;
  std::string token_;
};

// Raw bytes to the port and the reply's status line and body (for requests
// httplib's client would not send, or would not wait for the answer of).
struct RawReply {
  int status = 0;
  std::string text;
};
// Sends `head` then up to `body_bytes` bytes of body, stopping as soon as the
// server answers (a server that refuses a 10 MB body answers before reading it).
RawReply raw_request(int port, const std::string& head, std::size_t body_bytes,
                     std::chrono::milliseconds wait = std::chrono::seconds(10));

struct Event {
  std::uint64_t id = 0;
  std::string type;
  nlohmann::json data;
  std::chrono::steady_clock::time_point received;
};

// Follows GET /events?after=N on its own thread and keeps every event.
class EventStream {
 public:
  explicit EventStream(int port, std::uint64_t after = 0);
  ~EventStream();
  EventStream(const EventStream&) = delete;
  EventStream& operator=(const EventStream&) = delete;

  // The first event at or after index `*cursor` that matches; the cursor is
  // moved past it. Nothing when `timeout` passes first.
  std::optional<Event> next(const std::function<bool(const Event&)>& matches,
                            std::chrono::milliseconds timeout, std::size_t* cursor = nullptr);
  std::vector<Event> events() const;
  // The index the next event will have: where a job started now begins.
  std::size_t mark() const;
  // For a failure message: every event so far, one a line.
  std::string describe() const;

 private:
  void follow(std::uint64_t after);
  void parse(const char* data, std::size_t length);
  void dispatch();

  int port_;
  httplib::Client client_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<Event> events_;
  bool connected_ = false;
  bool stopping_ = false;
  bool ended_ = false;
  std::string pending_;     // bytes of an incomplete line
  Event building_;          // fields of the event being read
  std::string data_lines_;  // its data: lines
  std::thread thread_;
};

}  // namespace horizon::integration
