#include "horizon/client/daemon_client.hpp"

#include <chrono>
#include <string>

#include "horizon/json/bounded_parse.hpp"
#include "http.hpp"

namespace horizon::client {
namespace detail {
namespace {

// Ordinary requests answer at once; a start that checks free disk space or a
// relight may take seconds, never this long.
constexpr int kRequestReadTimeoutS = 30;

}  // namespace

std::unique_ptr<httplib::Client> open_http(const Endpoint& endpoint, int read_timeout_s) {
  auto http = std::make_unique<httplib::Client>(endpoint.url);
  if (!http->is_valid())
    throw ClientError("cannot use the daemon address " + endpoint.url);
  http->set_connection_timeout(5, 0);
  http->set_read_timeout(read_timeout_s, 0);
  http->set_write_timeout(5, 0);
  if (!endpoint.token.empty())
    http->set_bearer_token_auth(endpoint.token);
  return http;
}

void throw_transport_error(const Endpoint& endpoint, httplib::Error error) {
  if (error == httplib::Error::Connection || error == httplib::Error::ConnectionTimeout) {
    throw DaemonUnreachable(unreachable_message(endpoint.url));
  }
  throw ClientError("lost the connection to horizond at " + endpoint.url + " (" +
                    httplib::to_string(error) + ")");
}

void throw_api_failure(int status, const std::string& body) {
  const nlohmann::json reply = bounded_json::try_parse(body).value.value_or(nullptr);
  if (reply.is_object() && reply.contains("message") && reply["message"].is_string()) {
    const std::string code = reply.value("code", std::string("http_") + std::to_string(status));
    throw ApiFailure(status, code, reply["message"].get<std::string>());
  }
  const std::string start = body.substr(0, 200);
  throw ApiFailure(status, "http_" + std::to_string(status),
                   "horizond answered HTTP " + std::to_string(status) +
                       (start.empty() ? std::string() : ": " + start));
}

}  // namespace detail

struct DaemonClient::Http {
  std::unique_ptr<httplib::Client> client;
};

namespace {

// A connection lost sooner than this after the request was sent was closed by
// horizond before it read the request, not in the middle of serving it.
constexpr std::chrono::seconds kClosedAtOnce{1};

nlohmann::json reply_json(const httplib::Result& result, const Endpoint& endpoint) {
  if (!result)
    detail::throw_transport_error(endpoint, result.error());
  if (result->status < 200 || result->status > 299) {
    detail::throw_api_failure(result->status, result->body);
  }
  if (result->body.empty())
    return nlohmann::json::object();
  bounded_json::Parsed<nlohmann::json> reply = bounded_json::try_parse(result->body);
  if (!reply.value) {
    throw ClientError("horizond at " + endpoint.url + " answered something that is not JSON (" +
                      reply.failure.message() + ")");
  }
  return std::move(*reply.value);
}

}  // namespace

DaemonClient::DaemonClient(Endpoint endpoint)
    : endpoint_(std::move(endpoint)),
      http_(std::make_unique<Http>(
          Http{detail::open_http(endpoint_, detail::kRequestReadTimeoutS)})) {}

DaemonClient::~DaemonClient() = default;

nlohmann::json DaemonClient::get(const std::string& path) {
  const auto sent = std::chrono::steady_clock::now();
  httplib::Result result = http_->client->Get(path.c_str());
  // A GET changes nothing, so one whose connection horizond closed at once,
  // unread (a kept-alive connection it had just let go, or a burst of
  // connections from this address beyond its bound: docs/reliability.md), is
  // sent once more. A slow failure (a read timeout) is not: it would only
  // double the wait on a daemon that hangs.
  const bool closed_at_once =
      !result &&
      (result.error() == httplib::Error::Read || result.error() == httplib::Error::Write) &&
      std::chrono::steady_clock::now() - sent < kClosedAtOnce;
  if (closed_at_once)
    result = http_->client->Get(path.c_str());
  return reply_json(result, endpoint_);
}

nlohmann::json DaemonClient::post(const std::string& path, const nlohmann::json& body) {
  // Always a body with its Content-Length: the daemon refuses a POST without one (411).
  return reply_json(http_->client->Post(path.c_str(), body.dump(), "application/json"), endpoint_);
}

}  // namespace horizon::client
