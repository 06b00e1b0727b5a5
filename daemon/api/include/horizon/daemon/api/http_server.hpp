#pragma once

// horizond's HTTP layer on cpp-httplib: JSON routes, a server-sent-events
// route, and the rules every request passes first (DNS-rebinding Host check,
// bearer token beyond loopback, body size and Content-Length, no chunked
// uploads). Route handlers see an ApiRequest, never httplib, so the daemon's
// routes are testable without a socket.

#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <stop_token>
#include <string>
#include <vector>

namespace horizon::daemon::api {

// A refusal with a stable code, e.g. {404, "session_not_found", "no session ..."}.
class ApiError : public std::runtime_error {
 public:
  ApiError(int status, std::string code, const std::string& message)
      : std::runtime_error(message), status_(status), code_(std::move(code)) {}
  int status() const { return status_; }
  const std::string& code() const { return code_; }

 private:
  int status_;
  std::string code_;
};

struct ApiRequest {
  std::string method;
  std::string path;
  std::vector<std::string> captures;  // the route pattern's groups, in order
  std::map<std::string, std::string> query;
  std::string body;
  // The Last-Event-ID header: a browser's EventSource sends it when it
  // reconnects to an event stream, with the id of the last event it got.
  std::optional<std::string> last_event_id;

  // The body as JSON: {} when empty; ApiError 400 "malformed_json" otherwise.
  nlohmann::json json() const;
  std::optional<std::string> query_value(const std::string& key) const;
};

struct ApiReply {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;

  static ApiReply json(const nlohmann::json& value, int status = 200);
  static ApiReply bytes(std::string data, std::string content_type);
};

using RouteHandler = std::function<ApiReply(const ApiRequest&)>;
// One call per chunk of a stream: the next text to send (an SSE message or a
// keep-alive comment), or nullopt to end the stream. It should return within
// the keep-alive interval, and at once when `stop` is requested.
using StreamNext = std::function<std::optional<std::string>(std::stop_token stop)>;
using StreamHandler = std::function<StreamNext(const ApiRequest&)>;

struct HttpSettings {
  std::string listen_address = "127.0.0.1";
  int port = 8470;  // 0: any free port (tests), see HttpServer::port()
  // Required for mutating routes when listening beyond loopback; empty otherwise.
  std::string token;
  // Host header names accepted beside localhost, 127.0.0.1, [::1] and the
  // listen address itself.
  std::vector<std::string> host_names;
  std::size_t max_body_bytes = 64 * 1024;
  int worker_threads = 16;
  // At most this many event streams at once, so status requests always find a
  // worker: the rest of the pool stays free for them.
  int max_streams = 8;
  std::chrono::seconds read_timeout{5};
  std::chrono::seconds write_timeout{5};
};

// True for 127.0.0.0/8, ::1 and "localhost".
bool is_loopback(const std::string& address);

class HttpServer {
 public:
  // Throws std::invalid_argument when the settings are unsafe (beyond
  // loopback without a token; streams that would leave no worker free).
  explicit HttpServer(HttpSettings settings);
  ~HttpServer();
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  // `pattern` is a regular expression over the path, e.g. "/sessions/([^/]+)".
  // Mutating methods (POST, DELETE) need the token beyond loopback.
  void get(const std::string& pattern, RouteHandler handler);
  void post(const std::string& pattern, RouteHandler handler);
  void del(const std::string& pattern, RouteHandler handler);
  void stream(const std::string& pattern, StreamHandler handler);

  // Binds (std::runtime_error naming the address when it cannot) and serves
  // on a thread of its own.
  void start();
  // Ends every stream and stops accepting; idempotent.
  void stop();
  int port() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace horizon::daemon::api
