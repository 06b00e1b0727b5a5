#pragma once

// horizond's HTTP layer on Boost.Beast: JSON routes, a server-sent-events
// route, and the rules every request passes first (Host check, bearer token
// beyond loopback, strict framing: one Content-Length of digits, no chunked
// uploads, bounded header count and size). Route handlers see an ApiRequest,
// never Beast, so the daemon's routes are testable without a socket.
//
// Why Beast and not cpp-httplib (docs/reliability.md has the figures): the
// socket work is asynchronous on one thread, so a slow or silent client costs
// a socket, never a worker; every request has a total deadline (its head, then
// its body in proportion to its size); connections are bounded per client and
// in all; and the routes that must always answer (status, cancel, continue)
// run on a lane of their own that slow routes cannot fill.

#include <chrono>
#include <cstddef>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <stop_token>
#include <string>
#include <string_view>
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
  std::string path;                   // percent-decoded, valid UTF-8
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

  // Invalid UTF-8 in a string (a path echoed back, say) becomes U+FFFD
  // rather than an exception: a reply can always be sent.
  static ApiReply json(const nlohmann::json& value, int status = 200);
  static ApiReply bytes(std::string data, std::string content_type);
};

using RouteHandler = std::function<ApiReply(const ApiRequest&)>;
// One call per chunk of a stream: the next text to send (an SSE message or a
// keep-alive comment), or nullopt to end the stream. It should return within
// the keep-alive interval, and at once when `stop` is requested (the server
// stops, or the client went away).
using StreamNext = std::function<std::optional<std::string>(std::stop_token stop)>;
using StreamHandler = std::function<StreamNext(const ApiRequest&)>;

// Where a route's handler runs. Priority is for the few cheap routes that must
// answer within 100 ms whatever else is going on (status, cancel, continue):
// slow routes (relighting, image files) can fill the general lane, never that one.
enum class Lane { general, priority };

struct HttpSettings {
  std::string listen_address = "127.0.0.1";
  int port = 8470;  // 0: any free port (tests), see HttpServer::port()
  // Required for mutating routes when listening beyond loopback; empty otherwise.
  std::string token;
  // Host header names accepted beside localhost, 127.0.0.1, [::1] and the
  // listen address itself.
  std::vector<std::string> host_names;

  // What one request may be.
  std::size_t max_body_bytes = 64 * 1024;
  std::size_t max_header_bytes = 16 * 1024;  // request line and every field
  std::size_t max_header_fields = 100;

  // Total deadlines, not per read: a client sending a byte a second gets no
  // longer than these. The head (request line and fields) must arrive within
  // head_timeout of the connection opening or of the previous reply; the body
  // within body_timeout plus its length at min_body_rate.
  std::chrono::milliseconds head_timeout{std::chrono::seconds(5)};
  std::chrono::milliseconds body_timeout{std::chrono::seconds(2)};
  std::size_t min_body_bytes_per_second = 16 * 1024;
  // A reply must be taken within write_timeout plus its size at min_write_rate.
  std::chrono::milliseconds write_timeout{std::chrono::seconds(5)};
  std::size_t min_write_bytes_per_second = 256 * 1024;

  // Connections: in all, and from one client address. A new connection beyond
  // either bound closes the oldest one still sending its request (or idle
  // between requests), so slow clients can never lock the others out; when
  // every connection is busy with a reply or a stream, the newcomer gets 503.
  int max_connections = 256;
  int max_connections_per_client = 32;

  // Handler threads: the general lane and the priority lane; a lane's queue
  // beyond max_queued_requests is refused with 503 overloaded.
  int worker_threads = 4;
  int priority_threads = 2;
  int max_queued_requests = 64;
  // At most this many event streams at once (each holds a thread of its own).
  int max_streams = 8;
};

// True for 127.0.0.0/8, ::1 and "localhost".
bool is_loopback(const std::string& address);

class HttpServer {
 public:
  // Throws std::invalid_argument when the settings are unsafe (beyond
  // loopback without a token) or impossible (no worker, no connection).
  explicit HttpServer(HttpSettings settings);
  ~HttpServer();
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  // `pattern` is a regular expression over the decoded path, e.g.
  // "/sessions/([^/]+)"; the first registered route that matches the whole
  // path takes the request. Mutating methods (POST, DELETE) need the token
  // beyond loopback. Register every route before start().
  void get(const std::string& pattern, RouteHandler handler, Lane lane = Lane::general);
  void post(const std::string& pattern, RouteHandler handler, Lane lane = Lane::general);
  void del(const std::string& pattern, RouteHandler handler, Lane lane = Lane::general);
  void stream(const std::string& pattern, StreamHandler handler);

  // Binds (std::runtime_error naming the address when it cannot) and serves
  // on threads of its own.
  void start();
  // Ends every stream, closes every connection and stops accepting; idempotent.
  void stop();
  int port() const;

  // The whole request path without a socket: parses one request from `raw`
  // (what a client would send), applies every rule, runs its route on the
  // calling thread (a stream route: its handler and one chunk) and returns the
  // reply as it would go on the wire. For the fuzz target and tests; works
  // whether or not the server was started.
  std::string exchange_offline(std::string_view raw);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace horizon::daemon::api
