#include "http_wire.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cctype>
#include <iterator>

#include "http_target.hpp"
#include "routes_internal.hpp"

namespace horizon::daemon::api::wire {

namespace {

// An absolute URL or "*" would make the path ambiguous; a route's regex runs
// over the path, so its length is bounded too (libstdc++'s regex recurses per
// character).
constexpr std::size_t kMaxTargetBytes = 2048;

std::string lowercase(std::string_view text) {
  std::string out(text);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

bool all_digits(std::string_view text) {
  return !text.empty() &&
         std::all_of(text.begin(), text.end(), [](unsigned char c) { return std::isdigit(c); });
}

// "bench-1.lab:8470" -> "bench-1.lab", "[::1]:8470" -> "[::1]"; nullopt for
// anything else: "[::1]evil.com", "a:b:c", "host:", "host:99999x".
std::optional<std::string> host_name_of(std::string_view host) {
  std::string_view name = host;
  std::string_view rest;
  if (!host.empty() && host.front() == '[') {
    const std::size_t end = host.find(']');
    if (end == std::string_view::npos) {
      return std::nullopt;
    }
    name = host.substr(0, end + 1);
    rest = host.substr(end + 1);
  } else {
    const std::size_t colon = host.find(':');
    name = host.substr(0, colon);
    rest = colon == std::string_view::npos ? std::string_view{} : host.substr(colon);
  }
  if (!rest.empty() && (rest.front() != ':' || rest.size() > 6 || !all_digits(rest.substr(1)))) {
    return std::nullopt;
  }
  const bool name_chars_ok = std::all_of(name.begin(), name.end(), [](unsigned char c) {
    return std::isalnum(c) || c == '.' || c == '-' || c == '_' || c == ':' || c == '[' || c == ']';
  });
  if (name.empty() || !name_chars_ok) {
    return std::nullopt;
  }
  return lowercase(name);
}

bool equal_in_constant_time(std::string_view a, std::string_view b) {
  unsigned char difference = a.size() == b.size() ? 0 : 1;
  for (std::size_t i = 0; i < a.size(); ++i) {
    difference |= static_cast<unsigned char>(a[i] ^ (i < b.size() ? b[i] : 0));
  }
  return difference == 0;
}

bool is_mutating(http::verb method) {
  return method == http::verb::post || method == http::verb::put || method == http::verb::patch ||
         method == http::verb::delete_;
}

// The methods a route can have; anything else is refused before routing.
bool is_served(http::verb method) {
  return method == http::verb::get || method == http::verb::post || method == http::verb::delete_ ||
         method == http::verb::put || method == http::verb::patch;
}

std::size_t field_count(const RequestHeader& head) {
  return static_cast<std::size_t>(std::distance(head.begin(), head.end()));
}

int status_of(const std::string& code) {
  return detail::http_status_of(code);
}

Response json_response(int status, const nlohmann::json& body, unsigned version, bool keep_alive) {
  Response response{static_cast<http::status>(status), version};
  response.set(http::field::content_type, "application/json");
  response.body() = ApiReply::json(body).body;
  response.keep_alive(keep_alive);
  response.prepare_payload();
  return response;
}

}  // namespace

Rules::Rules(const HttpSettings& settings)
    : token_(settings.token),
      max_body_bytes_(settings.max_body_bytes),
      max_header_bytes_(settings.max_header_bytes),
      max_header_fields_(settings.max_header_fields) {
  hosts_ = {"localhost", "127.0.0.1", "[::1]"};
  const std::string listen = lowercase(settings.listen_address);
  if (listen != "0.0.0.0" && listen != "::") {
    hosts_.insert(listen.find(':') != std::string::npos && listen.front() != '['
                      ? "[" + listen + "]"
                      : listen);
  }
  for (const std::string& name : settings.host_names) {
    hosts_.insert(lowercase(name));
  }
}

void Rules::limit(RequestParser& parser) const {
  parser.header_limit(static_cast<std::uint32_t>(max_header_bytes_));
  parser.body_limit(max_body_bytes_);
}

std::optional<Refusal> Rules::check_host(const RequestHeader& head) const {
  if (head.count(http::field::host) != 1) {
    return Refusal{"bad_host", "the request needs exactly one Host header, not " +
                                   std::to_string(head.count(http::field::host))};
  }
  const std::string_view host = head[http::field::host];
  const std::optional<std::string> name = host_name_of(host);
  if (!name) {
    return Refusal{"bad_host", "the Host header '" + std::string(host) +
                                   "' is not a host name with an optional :port"};
  }
  if (hosts_.count(*name) == 0) {
    return Refusal{"foreign_host",
                   "the Host header '" + std::string(host) +
                       "' is not one of this daemon's names (api.host_names in the rig config)"};
  }
  return std::nullopt;
}

std::optional<Refusal> Rules::check_framing(const RequestParser& parser) const {
  const RequestHeader& head = parser.get();
  if (head.count(http::field::transfer_encoding) > 0) {
    return Refusal{"chunked_body_refused",
                   "chunked request bodies are refused; send a Content-Length"};
  }
  const std::size_t lengths = head.count(http::field::content_length);
  if (lengths > 1) {
    // Two lengths are how requests are smuggled past a proxy: refuse even equal ones.
    return Refusal{"bad_content_length", "the request has " + std::to_string(lengths) +
                                             " Content-Length headers; send exactly one"};
  }
  if (lengths == 1) {
    const std::string_view length = head[http::field::content_length];
    if (!all_digits(length)) {
      return Refusal{"bad_content_length",
                     "Content-Length '" + std::string(length) + "' is not a number of bytes"};
    }
    const std::uint64_t bytes = parser.content_length().value_or(0);
    if (bytes > max_body_bytes_) {
      return Refusal{"body_too_large", "the request body is " + std::to_string(bytes) +
                                           " bytes; at most " + std::to_string(max_body_bytes_) +
                                           " are accepted"};
    }
  } else if (is_mutating(head.method()) && head.method() != http::verb::delete_) {
    // A DELETE carries no body (curl -X DELETE sends no length).
    return Refusal{"length_required",
                   "a " + std::string(head.method_string()) + " needs a Content-Length header"};
  }
  if (const auto expect = head.find(http::field::expect); expect != head.end()) {
    if (lowercase(expect->value()) != "100-continue" || head.count(http::field::expect) != 1) {
      return Refusal{"expectation_failed", "the only Expect this daemon meets is 100-continue"};
    }
  }
  return std::nullopt;
}

std::optional<Refusal> Rules::check_token(const RequestHeader& head) const {
  if (!is_mutating(head.method()) || token_.empty()) {
    return std::nullopt;
  }
  const std::string_view auth = head[http::field::authorization];
  constexpr std::string_view prefix = "Bearer ";
  if (head.count(http::field::authorization) != 1 || auth.substr(0, prefix.size()) != prefix ||
      !equal_in_constant_time(auth.substr(prefix.size()), token_)) {
    return Refusal{"unauthorized",
                   "this route needs the daemon's bearer token (Authorization: Bearer ...)", true};
  }
  return std::nullopt;
}

std::variant<Refusal, Target> Rules::check_head(const RequestParser& parser) const {
  const RequestHeader& head = parser.get();
  if (field_count(head) > max_header_fields_) {
    return Refusal{"headers_too_large", "the request has " + std::to_string(field_count(head)) +
                                            " header fields; at most " +
                                            std::to_string(max_header_fields_) + " are accepted"};
  }
  if (auto refused = check_host(head)) {
    return *refused;
  }
  if (!is_served(head.method())) {
    return Refusal{"method_not_allowed", "this daemon serves GET, POST and DELETE, not " +
                                             std::string(head.method_string())};
  }
  if (head.target().size() > kMaxTargetBytes) {
    return Refusal{"uri_too_long", "the request target is " + std::to_string(head.target().size()) +
                                       " bytes; at most " + std::to_string(kMaxTargetBytes) +
                                       " are accepted"};
  }
  DecodedTarget decoded;
  if (const auto problem = decode_target(head.target(), decoded)) {
    return Refusal{problem->code, problem->message};
  }
  if (auto refused = check_framing(parser)) {
    return *refused;
  }
  if (auto refused = check_token(head)) {
    return *refused;
  }
  return Target{std::string(head.method_string()), std::move(decoded.path),
                std::move(decoded.query)};
}

Refusal refusal_of_parse_error(const boost::system::error_code& error) {
  if (error == http::error::header_limit) {
    return {"headers_too_large", "the request's header is larger than this daemon accepts"};
  }
  if (error == http::error::body_limit) {
    return {"body_too_large", "the request body is larger than this daemon accepts"};
  }
  if (error == http::error::bad_content_length) {
    return {"bad_content_length", "the Content-Length is not one number of bytes"};
  }
  return {"malformed_request", "the request is not well-formed HTTP/1.1: " + error.message()};
}

Response reply_response(const ApiReply& reply, unsigned version, bool keep_alive) {
  Response response{static_cast<http::status>(reply.status), version};
  response.set(http::field::content_type, reply.content_type);
  response.body() = reply.body;
  // Every error closes the connection: a client that got one is either
  // confused or hostile, and either way starts afresh.
  response.keep_alive(keep_alive && reply.status < 400);
  response.prepare_payload();
  return response;
}

Response refusal_response(const Refusal& refusal, unsigned version) {
  Response response =
      json_response(status_of(refusal.code), {{"code", refusal.code}, {"message", refusal.message}},
                    version, false);
  if (refusal.ask_for_token) {
    response.set(http::field::www_authenticate, "Bearer");
  }
  return response;
}

ApiReply run_handler(const RouteHandler& handler, const ApiRequest& request) noexcept {
  const auto error_reply = [](int status, const std::string& code, const std::string& message) {
    return ApiReply::json({{"code", code}, {"message", message}}, status);
  };
  try {
    try {
      return handler(request);
    } catch (const ApiError& error) {
      return error_reply(error.status(), error.code(), error.what());
    } catch (const std::exception& error) {
      spdlog::error("{} {}: {}", request.method, request.path, error.what());
      return error_reply(500, "internal_error", error.what());
    } catch (...) {
      spdlog::error("{} {}: an unknown exception", request.method, request.path);
      return error_reply(500, "internal_error", "the route failed with an unknown exception");
    }
  } catch (...) {
    // Building the error reply itself failed (out of memory): a bare 500.
    return ApiReply{500, "application/json", R"({"code":"internal_error","message":""})"};
  }
}

ApiRequest api_request(const Target& target, const RequestHeader& head,
                       std::vector<std::string> captures, std::string body) {
  ApiRequest request;
  request.method = target.method;
  request.path = target.path;
  request.query = target.query;
  request.captures = std::move(captures);
  request.body = std::move(body);
  if (const auto found = head.find("Last-Event-ID"); found != head.end()) {
    request.last_event_id = std::string(found->value());
  }
  return request;
}

void RouteTable::add(std::string method, const std::string& pattern, RouteHandler handler,
                     Lane lane) {
  routes_.push_back({std::move(method), std::regex(pattern), std::move(handler), {}, lane});
}

void RouteTable::add_stream(const std::string& pattern, StreamHandler handler) {
  routes_.push_back({"GET", std::regex(pattern), {}, std::move(handler), Lane::general});
}

std::optional<RouteTable::Found> RouteTable::find(const std::string& method,
                                                  const std::string& path) const {
  for (const Route& route : routes_) {
    std::smatch match;
    if (route.method != method || !std::regex_match(path, match, route.pattern)) {
      continue;
    }
    Found found;
    if (route.stream) {
      found.stream = &route.stream;
    } else {
      found.handler = &route.handler;
    }
    found.lane = route.lane;
    for (std::size_t i = 1; i < match.size(); ++i) {
      found.captures.push_back(match[i].str());
    }
    return found;
  }
  return std::nullopt;
}

Refusal no_route(const Target& target) {
  return {"no_such_route", "no route " + target.method + " " + target.path};
}

}  // namespace horizon::daemon::api::wire
