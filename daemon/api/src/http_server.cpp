#include "horizon/daemon/api/http_server.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <future>
#include <sstream>
#include <thread>

#include "horizon/json/bounded_parse.hpp"
#include "http_connection.hpp"
#include "http_wire.hpp"
#include "http_workers.hpp"

namespace horizon::daemon::api {

namespace {

namespace net = boost::asio;
namespace http = boost::beast::http;
using tcp = net::ip::tcp;
using boost::system::error_code;

std::string lowercase(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

// When accept fails for want of file descriptors, try again after this
// rather than spinning.
constexpr std::chrono::milliseconds kAcceptRetry{100};

// Refused newcomers whose refusal is still on its way, beyond the table's bound.
constexpr int kMaxLingeringRefusals = 32;

void check_settings(const HttpSettings& s) {
  if (!is_loopback(s.listen_address) && s.token.empty()) {
    throw std::invalid_argument("listening on " + s.listen_address +
                                " (beyond loopback) needs a token (api.token_file)");
  }
  if (s.worker_threads < 1 || s.priority_threads < 1 || s.max_queued_requests < 1) {
    throw std::invalid_argument("the HTTP server needs at least one thread and queue slot a lane");
  }
  if (s.max_connections < 1 || s.max_connections_per_client < 1 || s.max_streams < 0) {
    throw std::invalid_argument("the HTTP server needs room for at least one connection");
  }
}

// The head of `raw` and, when it passes the rules, its body: what a
// connection reads, from a string. A refusal when either is wrong or short.
std::variant<wire::Refusal, wire::Target> parse_offline(std::string_view raw,
                                                        wire::RequestParser& parser,
                                                        const wire::Rules& rules) {
  error_code error;
  std::size_t used = parser.put(net::buffer(raw.data(), raw.size()), error);
  if (error == http::error::need_more) {
    return wire::Refusal{"request_timeout", "the request ended before its head did"};
  }
  if (error) {
    return wire::refusal_of_parse_error(error);
  }
  auto checked = rules.check_head(parser);
  if (std::holds_alternative<wire::Refusal>(checked)) {
    return checked;
  }
  parser.eager(true);
  while (!parser.is_done()) {
    const std::size_t got = parser.put(net::buffer(raw.data() + used, raw.size() - used), error);
    used += got;
    if (error && error != http::error::need_more) {
      return wire::refusal_of_parse_error(error);
    }
    if (got == 0 && !parser.is_done()) {
      return wire::Refusal{"request_timeout", "the request ended before its body did"};
    }
  }
  return checked;
}

std::string wire_text(const wire::Response& response) {
  std::ostringstream text;
  text << response;
  return text.str();
}

}  // namespace

nlohmann::json ApiRequest::json() const {
  if (body.empty()) {
    return nlohmann::json::object();
  }
  bounded_json::Parsed<nlohmann::json> parsed = bounded_json::try_parse(body);
  if (!parsed.value) {
    throw ApiError(400, "malformed_json", "the request body is " + parsed.failure.message());
  }
  return std::move(*parsed.value);
}

std::optional<std::string> ApiRequest::query_value(const std::string& key) const {
  const auto found = query.find(key);
  if (found == query.end()) {
    return std::nullopt;
  }
  return found->second;
}

ApiReply ApiReply::json(const nlohmann::json& value, int status) {
  return {status, "application/json",
          value.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace)};
}

ApiReply ApiReply::bytes(std::string data, std::string content_type) {
  return {200, std::move(content_type), std::move(data)};
}

bool is_loopback(const std::string& address) {
  const std::string a = lowercase(address);
  return a == "localhost" || a == "::1" || a == "[::1]" || a.rfind("127.", 0) == 0;
}

// Members in the order they are built; the I/O context first, so every
// socket and timer is gone before it.
struct HttpServer::Impl {
  explicit Impl(HttpSettings s)
      : settings(std::move(s)),
        rules(settings),
        general(settings.worker_threads, static_cast<std::size_t>(settings.max_queued_requests)),
        priority(settings.priority_threads, static_cast<std::size_t>(settings.max_queued_requests)),
        streams(settings.max_streams),
        table(settings.max_connections, settings.max_connections_per_client),
        core{settings, rules, routes, io, general, priority, streams, table} {}

  void accept() {
    acceptor.async_accept([this](const error_code& error, tcp::socket socket) {
      if (!acceptor.is_open()) {
        return;  // stopping
      }
      if (error) {
        spdlog::warn("http: accepting a connection failed ({}); retrying", error.message());
        retry.expires_after(kAcceptRetry);
        retry.async_wait([this](const error_code& waited) {
          if (!waited) {
            accept();
          }
        });
        return;
      }
      admit(std::move(socket));
      accept();
    });
  }

  void admit(tcp::socket socket) {
    error_code error;
    const tcp::endpoint peer = socket.remote_endpoint(error);
    if (error) {
      return;  // gone already
    }
    socket.set_option(tcp::no_delay(true), error);
    if (table.make_room(peer.address())) {
      auto connection = std::make_shared<wire::Connection>(core, std::move(socket), peer.address());
      table.add(connection);
      connection->start();
      return;
    }
    // Every connection is busy with a reply or a stream. The newcomer hears
    // why, on a connection outside the table that lingers a moment so the
    // refusal is not lost to a reset; beyond a few such, it is just closed.
    if (core.lingering_refusals >= kMaxLingeringRefusals) {
      socket.close(error);
      return;
    }
    std::make_shared<wire::Connection>(core, std::move(socket), peer.address())
        ->refuse_at_once({"too_many_connections",
                          "every connection this daemon allows is busy; try again in a moment"});
  }

  // Closes the acceptor and every connection, on the I/O thread.
  void close_everything() {
    error_code ignored;
    acceptor.close(ignored);
    retry.cancel();
    table.close_all();
  }

  HttpSettings settings;
  net::io_context io{1};
  net::executor_work_guard<net::io_context::executor_type> work{io.get_executor()};
  tcp::acceptor acceptor{io};
  net::steady_timer retry{io};
  wire::Rules rules;
  wire::RouteTable routes;
  wire::WorkerLane general;
  wire::WorkerLane priority;
  wire::StreamRunner streams;
  wire::ConnectionTable table;
  wire::ServerCore core;
  std::thread thread;
  std::atomic<bool> stopped{false};
  int bound_port = 0;
};

HttpServer::HttpServer(HttpSettings settings) {
  check_settings(settings);
  impl_ = std::make_unique<Impl>(std::move(settings));
}

HttpServer::~HttpServer() {
  stop();
}

void HttpServer::get(const std::string& pattern, RouteHandler handler, Lane lane) {
  impl_->routes.add("GET", pattern, std::move(handler), lane);
}

void HttpServer::post(const std::string& pattern, RouteHandler handler, Lane lane) {
  impl_->routes.add("POST", pattern, std::move(handler), lane);
}

void HttpServer::del(const std::string& pattern, RouteHandler handler, Lane lane) {
  impl_->routes.add("DELETE", pattern, std::move(handler), lane);
}

void HttpServer::stream(const std::string& pattern, StreamHandler handler) {
  impl_->routes.add_stream(pattern, std::move(handler));
}

void HttpServer::start() {
  Impl& impl = *impl_;
  const HttpSettings& s = impl.settings;
  const std::string address = s.listen_address == "localhost" ? "127.0.0.1" : s.listen_address;
  const auto cannot_listen = [&](const std::string& why) {
    return std::runtime_error("cannot listen on " + s.listen_address + ":" +
                              std::to_string(s.port) + " (" + why + ")");
  };
  error_code error;
  const net::ip::address ip = net::ip::make_address(address, error);
  if (error) {
    throw cannot_listen("not an IP address of this machine");
  }
  const tcp::endpoint endpoint(ip, static_cast<unsigned short>(s.port));
  impl.acceptor.open(endpoint.protocol(), error);
  // SO_REUSEADDR lets a restart bind while old connections linger in
  // TIME_WAIT; SO_REUSEPORT is never set, so a second horizond cannot share the port.
  if (!error) {
    impl.acceptor.set_option(tcp::acceptor::reuse_address(true), error);
  }
  if (!error) {
    impl.acceptor.bind(endpoint, error);
  }
  if (!error) {
    impl.acceptor.listen(net::socket_base::max_listen_connections, error);
  }
  if (error) {
    error_code ignored;
    impl.acceptor.close(ignored);
    throw cannot_listen(error == net::error::address_in_use
                            ? "is another horizond running?"
                            : error.message() + "; is the address this machine's?");
  }
  impl.bound_port = impl.acceptor.local_endpoint().port();
  impl.accept();
  impl.thread = std::thread([&impl] {
    for (;;) {
      try {
        impl.io.run();
        return;
      } catch (const std::exception& failure) {
        // A handler threw (a bug): log it and keep serving; the connection it
        // belonged to is dropped with it.
        spdlog::error("http: {}", failure.what());
      }
    }
  });
}

void HttpServer::stop() {
  Impl& impl = *impl_;
  if (impl.stopped.exchange(true)) {
    return;
  }
  if (impl.thread.joinable()) {
    std::promise<void> closed;
    net::post(impl.io, [&impl, &closed] {
      impl.close_everything();
      closed.set_value();
    });
    closed.get_future().wait();
  } else {
    impl.close_everything();
  }
  // The streams and handlers still running end with the I/O thread alive, so
  // their last writes complete (with an error) instead of waiting forever.
  impl.streams.stop();
  impl.general.stop();
  impl.priority.stop();
  impl.work.reset();
  impl.io.stop();
  if (impl.thread.joinable()) {
    impl.thread.join();
  }
  // What the lanes posted last runs now, against closed connections.
  impl.io.restart();
  impl.io.poll();
}

int HttpServer::port() const {
  return impl_->bound_port;
}

std::string HttpServer::exchange_offline(std::string_view raw) {
  Impl& impl = *impl_;
  wire::RequestParser parser;
  impl.rules.limit(parser);
  parser.eager(false);
  auto parsed = parse_offline(raw, parser, impl.rules);
  const unsigned version = parser.is_header_done() ? parser.get().version() : 11;
  if (const auto* refused = std::get_if<wire::Refusal>(&parsed)) {
    return wire_text(wire::refusal_response(*refused, version));
  }
  const wire::Target& target = std::get<wire::Target>(parsed);
  auto found = impl.routes.find(target.method, target.path);
  if (!found) {
    return wire_text(wire::refusal_response(wire::no_route(target), version));
  }
  ApiRequest request = wire::api_request(target, parser.get(), std::move(found->captures),
                                         std::move(parser.get().body()));
  if (found->handler != nullptr) {
    return wire_text(wire::reply_response(wire::run_handler(*found->handler, request), version,
                                          parser.get().keep_alive()));
  }
  try {
    const StreamNext next = (*found->stream)(request);
    const std::optional<std::string> chunk = next(std::stop_token{});
    return "HTTP/1.1 200 OK\r\nContent-Type: text/event-stream\r\n\r\n" + chunk.value_or("");
  } catch (const ApiError& error) {
    return wire_text(wire::reply_response(
        ApiReply::json({{"code", error.code()}, {"message", error.what()}}, error.status()),
        version, false));
  }
}

}  // namespace horizon::daemon::api
