#pragma once

// A stand-in for horizond on 127.0.0.1 (any free port) for the client's tests:
// it serves the routes of docs/api.md the client uses, with scripted events,
// and records every request in the order it arrived.

#include <httplib.h>

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

namespace horizon::client::fakes {

struct RecordedRequest {
  std::string method;
  std::string target;  // path and query, e.g. "/events?after=3"
  std::string body;
  std::string authorization;
};

class FakeDaemon {
 public:
  // What a start, a continue or a cancel does: publish events, set the reply.
  using Script = std::function<void(FakeDaemon& daemon, const httplib::Request& request,
                                    httplib::Response& response)>;

  FakeDaemon();
  ~FakeDaemon();
  FakeDaemon(const FakeDaemon&) = delete;
  FakeDaemon& operator=(const FakeDaemon&) = delete;

  std::string url() const { return "http://127.0.0.1:" + std::to_string(port_); }
  std::vector<RecordedRequest> requests() const;
  // "METHOD target" of every request, in order.
  std::vector<std::string> request_lines() const;

  std::uint64_t publish(const std::string& type, nlohmann::json data);
  // Ends the open event streams (as a dropped connection would).
  void drop_streams();

  // Defaults: a capture that asks "place the target" (prompt 7), then on
  // continue finishes complete; a cancel ends the job interrupted.
  Script on_start;
  Script on_continue;
  Script on_cancel;
  nlohmann::json status = {{"state", "idle"}};        // set before the client runs, or:
  nlohmann::json sessions = nlohmann::json::array();  // GET /sessions (set before it runs)
  void set_status(nlohmann::json value);
  std::string job_id = "2026-12-15T010203-small-objects";

  static void reply_error(httplib::Response& response, int status, const std::string& code,
                          const std::string& message);

 private:
  void record(const httplib::Request& request);
  void add_routes();
  bool next_events(std::uint64_t& cursor, std::uint64_t generation, std::string& out);

  httplib::Server server_;
  std::thread thread_;
  int port_ = 0;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<RecordedRequest> requests_;
  std::deque<std::pair<std::uint64_t, std::string>> events_;  // sequence, SSE text
  std::uint64_t last_ = 0;
  std::uint64_t stream_generation_ = 0;
  bool stopping_ = false;
};

// The events a capture publishes, for scripts.
void publish_progress(FakeDaemon& daemon, const std::string& step, double fraction);
void publish_job_done(FakeDaemon& daemon, const std::string& state,
                      nlohmann::json failure = nullptr);

}  // namespace horizon::client::fakes
