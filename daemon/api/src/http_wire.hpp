#pragma once

// The protocol half of horizond's HTTP layer, without sockets: the rules a
// request's head must pass, the route table, and how replies and refusals are
// framed. The connections (http_connection.cpp) and the offline exchange of
// the fuzz target (http_server.cpp) both go through it, so what the fuzzer
// explores is what a client meets.

#include <cstdint>
#include <map>
#include <optional>
#include <regex>
#include <set>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "beast.hpp"
#include "horizon/daemon/api/http_server.hpp"

namespace horizon::daemon::api::wire {

namespace http = boost::beast::http;
using RequestHeader = http::request_header<>;
using RequestParser = http::request_parser<http::string_body>;
using Response = http::response<http::string_body>;

// A request refused before its route: sent at once, then the connection
// closes. The status comes from the code (docs/api.md's one table).
struct Refusal {
  std::string code;
  std::string message;
  bool ask_for_token = false;  // adds WWW-Authenticate: Bearer
};

// What a head that passed every rule asks for.
struct Target {
  std::string method;
  std::string path;  // decoded
  std::map<std::string, std::string> query;
};

class Rules {
 public:
  explicit Rules(const HttpSettings& settings);

  // Every rule that needs only the head: the request target, the Host, the
  // body's framing and size, the token. The body is not read yet, so a
  // refused request costs no more than its head.
  std::variant<Refusal, Target> check_head(const RequestParser& parser) const;

  // A parser with the size limits set: the header's bytes and the body's.
  void limit(RequestParser& parser) const;

 private:
  std::optional<Refusal> check_host(const RequestHeader& head) const;
  std::optional<Refusal> check_framing(const RequestParser& parser) const;
  std::optional<Refusal> check_token(const RequestHeader& head) const;

  std::set<std::string> hosts_;
  std::string token_;
  std::size_t max_body_bytes_;
  std::size_t max_header_bytes_;
  std::size_t max_header_fields_;
};

// A Beast parse error (bad request line, header too large, a Content-Length
// that is not one number, ...) as the refusal the client gets.
Refusal refusal_of_parse_error(const boost::system::error_code& error);

// The bytes of a reply or a refusal. Refusals always close the connection.
Response reply_response(const ApiReply& reply, unsigned version, bool keep_alive);
Response refusal_response(const Refusal& refusal, unsigned version);

// Runs a handler and turns whatever it throws into a reply: ApiError into its
// status and code, anything else into 500 internal_error.
ApiReply run_handler(const RouteHandler& handler, const ApiRequest& request) noexcept;

// The request a route sees, from the head's target, the route's captures and
// the body.
ApiRequest api_request(const Target& target, const RequestHeader& head,
                       std::vector<std::string> captures, std::string body);

class RouteTable {
 public:
  struct Found {
    const RouteHandler* handler = nullptr;  // exactly one of these two is set
    const StreamHandler* stream = nullptr;
    Lane lane = Lane::general;
    std::vector<std::string> captures;
  };

  void add(std::string method, const std::string& pattern, RouteHandler handler, Lane lane);
  void add_stream(const std::string& pattern, StreamHandler handler);
  // The first route of `method` whose pattern matches the whole path.
  std::optional<Found> find(const std::string& method, const std::string& path) const;

 private:
  struct Route {
    std::string method;
    std::regex pattern;
    RouteHandler handler;
    StreamHandler stream;
    Lane lane;
  };
  std::vector<Route> routes_;
};

// The 404 of a path no route takes.
Refusal no_route(const Target& target);

}  // namespace horizon::daemon::api::wire
