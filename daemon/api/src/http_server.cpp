#include "horizon/daemon/api/http_server.hpp"

#include <httplib.h>
#include <spdlog/spdlog.h>
#include <sys/socket.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <regex>
#include <set>
#include <thread>

#include "horizon/json/bounded_parse.hpp"

namespace horizon::daemon::api {

namespace {

std::string lowercase(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

// "bench-1.lab:8470" -> "bench-1.lab", "[::1]:8470" -> "[::1]".
std::string host_without_port(const std::string& host) {
  if (!host.empty() && host.front() == '[') {
    const auto end = host.find(']');
    return end == std::string::npos ? host : host.substr(0, end + 1);
  }
  return host.substr(0, host.find(':'));
}

bool equal_in_constant_time(const std::string& a, const std::string& b) {
  unsigned char difference = a.size() == b.size() ? 0 : 1;
  for (std::size_t i = 0; i < a.size(); ++i) {
    difference |= static_cast<unsigned char>(a[i] ^ (i < b.size() ? b[i] : 0));
  }
  return difference == 0;
}

bool is_mutating(const std::string& method) {
  return method == "POST" || method == "PUT" || method == "PATCH" || method == "DELETE";
}

void send_error(httplib::Response& res, int status, const std::string& code,
                const std::string& message) {
  res.status = status;
  res.set_content(nlohmann::json{{"code", code}, {"message", message}}.dump(), "application/json");
}

ApiRequest to_api(const httplib::Request& req) {
  ApiRequest out;
  out.method = req.method;
  out.path = req.path;
  for (std::size_t i = 1; i < req.matches.size(); ++i) {
    out.captures.push_back(req.matches[i].str());
  }
  for (const auto& [key, value] : req.params) {
    out.query.emplace(key, value);
  }
  out.body = req.body;
  if (req.has_header("Last-Event-ID")) {
    out.last_event_id = req.get_header_value("Last-Event-ID");
  }
  return out;
}

void apply(const ApiReply& reply, httplib::Response& res) {
  res.status = reply.status;
  res.set_content(reply.body, reply.content_type);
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
  return {status, "application/json", value.dump()};
}

ApiReply ApiReply::bytes(std::string data, std::string content_type) {
  return {200, std::move(content_type), std::move(data)};
}

bool is_loopback(const std::string& address) {
  const std::string a = lowercase(address);
  return a == "localhost" || a == "::1" || a == "[::1]" || a.rfind("127.", 0) == 0;
}

struct HttpServer::Impl {
  explicit Impl(HttpSettings s) : settings(std::move(s)) {
    hosts = {"localhost", "127.0.0.1", "[::1]"};
    if (settings.listen_address != "0.0.0.0" && settings.listen_address != "::") {
      hosts.insert(lowercase(settings.listen_address));
    }
    for (const std::string& name : settings.host_names) {
      hosts.insert(lowercase(name));
    }
  }

  // The rules every request passes before its route; true when refused.
  bool refuse(const httplib::Request& req, httplib::Response& res) const {
    const std::string host = lowercase(host_without_port(req.get_header_value("Host")));
    if (hosts.count(host) == 0) {
      send_error(res, 403, "foreign_host",
                 "the Host header '" + req.get_header_value("Host") +
                     "' is not one of this daemon's names (api.host_names in the rig config)");
      return true;
    }
    if (req.has_header("Transfer-Encoding")) {
      send_error(res, 411, "chunked_body_refused",
                 "chunked request bodies are refused; send a Content-Length");
      return true;
    }
    if (req.has_header("Content-Length")) {
      const std::string length = req.get_header_value("Content-Length");
      std::size_t bytes = 0;
      try {
        bytes = std::stoull(length);
      } catch (const std::exception&) {
        send_error(res, 400, "bad_content_length",
                   "Content-Length '" + length + "' is not a number");
        return true;
      }
      if (bytes > settings.max_body_bytes) {
        send_error(res, 413, "body_too_large",
                   "the request body is " + length + " bytes; at most " +
                       std::to_string(settings.max_body_bytes) + " are accepted");
        return true;
      }
    } else if (is_mutating(req.method) && req.method != "DELETE") {
      // Without a length httplib would read until the client closes. A DELETE
      // carries no body (curl -X DELETE sends no length): dispatch_delete.
      send_error(res, 411, "length_required", "a " + req.method + " needs a Content-Length header");
      return true;
    }
    if (is_mutating(req.method) && !settings.token.empty()) {
      const std::string auth = req.get_header_value("Authorization");
      const std::string prefix = "Bearer ";
      if (auth.rfind(prefix, 0) != 0 ||
          !equal_in_constant_time(auth.substr(prefix.size()), settings.token)) {
        res.set_header("WWW-Authenticate", "Bearer");
        send_error(res, 401, "unauthorized",
                   "this route needs the daemon's bearer token (Authorization: Bearer ...)");
        return true;
      }
    }
    return false;
  }

  // A DELETE without Content-Length, routed here before httplib would wait
  // for a body until the client closes.
  void dispatch_delete(const httplib::Request& req, httplib::Response& res) const {
    for (const auto& [pattern, handler] : deletes) {
      std::smatch match;
      if (!std::regex_match(req.path, match, pattern)) {
        continue;
      }
      ApiRequest api = to_api(req);
      api.captures.clear();
      for (std::size_t i = 1; i < match.size(); ++i) {
        api.captures.push_back(match[i].str());
      }
      respond(handler, api, res);
      return;
    }
    send_error(res, 404, "no_such_route", "no route " + req.method + " " + req.path);
  }

  static void respond(const RouteHandler& handler, const ApiRequest& api, httplib::Response& res) {
    try {
      apply(handler(api), res);
    } catch (const ApiError& error) {
      send_error(res, error.status(), error.code(), error.what());
    } catch (const std::exception& error) {
      spdlog::error("{} {}: {}", api.method, api.path, error.what());
      send_error(res, 500, "internal_error", error.what());
    }
  }

  httplib::Server::Handler route(RouteHandler handler) const {
    return [handler = std::move(handler)](const httplib::Request& req, httplib::Response& res) {
      respond(handler, to_api(req), res);
    };
  }

  httplib::Server::Handler stream_route(StreamHandler handler) {
    return
        [this, handler = std::move(handler)](const httplib::Request& req, httplib::Response& res) {
          if (streams.fetch_add(1) >= settings.max_streams) {
            streams.fetch_sub(1);
            send_error(res, 503, "too_many_streams",
                       "at most " + std::to_string(settings.max_streams) +
                           " event streams may be open at once; close one");
            return;
          }
          std::shared_ptr<StreamNext> next;
          try {
            next = std::make_shared<StreamNext>(handler(to_api(req)));
          } catch (const ApiError& error) {
            streams.fetch_sub(1);
            send_error(res, error.status(), error.code(), error.what());
            return;
          }
          res.set_header("Cache-Control", "no-cache");
          res.set_header("X-Accel-Buffering", "no");  // a reverse proxy must not buffer it
          res.set_chunked_content_provider(
              "text/event-stream",
              [this, next](std::size_t /*offset*/, httplib::DataSink& sink) {
                const std::optional<std::string> chunk =
                    stopping.stop_requested() ? std::nullopt : (*next)(stopping.get_token());
                if (!chunk) {
                  sink.done();
                  return true;
                }
                return sink.write(chunk->data(), chunk->size());
              },
              [this](bool /*success*/) { streams.fetch_sub(1); });
        };
  }

  HttpSettings settings;
  std::set<std::string> hosts;
  std::vector<std::pair<std::regex, RouteHandler>> deletes;  // also given to httplib
  httplib::Server server;
  std::thread thread;
  std::stop_source stopping;
  std::atomic<int> streams{0};
  std::atomic<bool> listen_returned{false};
  int bound_port = 0;
};

HttpServer::HttpServer(HttpSettings settings) : impl_(std::make_unique<Impl>(std::move(settings))) {
  const HttpSettings& s = impl_->settings;
  if (!is_loopback(s.listen_address) && s.token.empty()) {
    throw std::invalid_argument("listening on " + s.listen_address +
                                " (beyond loopback) needs a token (api.token_file)");
  }
  if (s.max_streams < 0 || s.max_streams + 4 > s.worker_threads) {
    throw std::invalid_argument("the HTTP pool needs at least 4 workers beyond its " +
                                std::to_string(s.max_streams) + " event streams");
  }
  httplib::Server& server = impl_->server;
  const auto workers = static_cast<std::size_t>(s.worker_threads);
  server.new_task_queue = [workers] { return new httplib::ThreadPool(workers); };
  server.set_read_timeout(s.read_timeout);
  server.set_write_timeout(s.write_timeout);
  server.set_keep_alive_timeout(5);
  server.set_payload_max_length(s.max_body_bytes);
  // httplib's default adds SO_REUSEPORT, which would let a second horizond bind
  // the same port and take half the requests; a restart only needs SO_REUSEADDR.
  server.set_socket_options([](socket_t sock) {
    const int yes = 1;
    ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  server.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
    if (impl_->refuse(req, res)) {
      return httplib::Server::HandlerResponse::Handled;
    }
    if (req.method == "DELETE" && !req.has_header("Content-Length")) {
      impl_->dispatch_delete(req, res);
      return httplib::Server::HandlerResponse::Handled;
    }
    return httplib::Server::HandlerResponse::Unhandled;
  });
  server.set_error_handler([](const httplib::Request& req, httplib::Response& res) {
    if (!res.body.empty()) {
      return;  // a route's own JSON error
    }
    if (res.status == 404) {
      send_error(res, 404, "no_such_route", "no route " + req.method + " " + req.path);
    } else {
      send_error(res, res.status, "http_" + std::to_string(res.status),
                 "the request was refused (HTTP " + std::to_string(res.status) + ")");
    }
  });
}

HttpServer::~HttpServer() {
  stop();
}

void HttpServer::get(const std::string& pattern, RouteHandler handler) {
  impl_->server.Get(pattern, impl_->route(std::move(handler)));
}

void HttpServer::post(const std::string& pattern, RouteHandler handler) {
  impl_->server.Post(pattern, impl_->route(std::move(handler)));
}

void HttpServer::del(const std::string& pattern, RouteHandler handler) {
  impl_->deletes.emplace_back(std::regex(pattern), handler);
  impl_->server.Delete(pattern, impl_->route(std::move(handler)));
}

void HttpServer::stream(const std::string& pattern, StreamHandler handler) {
  impl_->server.Get(pattern, impl_->stream_route(std::move(handler)));
}

void HttpServer::start() {
  const HttpSettings& s = impl_->settings;
  httplib::Server& server = impl_->server;
  const std::string address = s.listen_address == "localhost" ? "127.0.0.1" : s.listen_address;
  const int port = s.port == 0 ? server.bind_to_any_port(address)
                               : (server.bind_to_port(address, s.port) ? s.port : -1);
  if (port < 0) {
    throw std::runtime_error("cannot listen on " + s.listen_address + ":" + std::to_string(s.port) +
                             " (is another horizond running, or the address not this machine's?)");
  }
  impl_->bound_port = port;
  impl_->thread = std::thread([&server, &done = impl_->listen_returned] {
    server.listen_after_bind();
    done = true;
  });
  // httplib's stop() does nothing until the accept loop runs, so a stop right
  // after start would wait forever: return only once it runs.
  while (!server.is_running() && !impl_->listen_returned) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  if (!server.is_running()) {
    stop();
    throw std::runtime_error("cannot serve on " + s.listen_address + ":" + std::to_string(port));
  }
}

void HttpServer::stop() {
  impl_->stopping.request_stop();
  impl_->server.stop();
  if (impl_->thread.joinable()) {
    impl_->thread.join();
  }
}

int HttpServer::port() const {
  return impl_->bound_port;
}

}  // namespace horizon::daemon::api
