#include "http_test_server.hpp"

#include <gtest/gtest.h>

#include <thread>

namespace horizon::daemon::api::testing {

using namespace std::chrono_literals;

TestHttpServer::TestHttpServer(HttpSettings settings) {
  settings.port = 0;
  server_ = std::make_unique<HttpServer>(settings);
  HttpServer& s = *server_;
  s.get(
      "/status",
      [](const ApiRequest&) {
        return ApiReply::json({{"state", "idle"}});
      },
      Lane::priority);
  s.post("/echo", [](const ApiRequest& request) { return ApiReply::json(request.json()); });
  s.get("/query", [](const ApiRequest& request) { return ApiReply::json(request.query); });
  s.get("/sessions/([^/]+)", [](const ApiRequest& request) {
    return ApiReply::json({{"id", request.captures.at(0)}});
  });
  s.del("/sessions/([^/]+)", [](const ApiRequest& request) {
    return ApiReply::json({{"deleted", request.captures.at(0)}});
  });
  s.get("/fails",
        [](const ApiRequest&) -> ApiReply { throw std::runtime_error("the disk caught fire"); });
  s.get("/refuses",
        [](const ApiRequest&) -> ApiReply { throw ApiError(409, "busy", "a capture is running"); });
  // Echoes what a client controls into an error message, as routes do with ids.
  s.get("/echo-header", [](const ApiRequest& request) -> ApiReply {
    throw ApiError(400, "invalid_argument",
                   "Last-Event-ID \"" + request.last_event_id.value_or("") + "\" is not a number");
  });
  s.get("/slow", [this](const ApiRequest&) {
    ++slow_inside_;
    std::unique_lock lock(mutex_);
    released_.wait(lock, [this] { return !held_; });
    --slow_inside_;
    return ApiReply::json({{"slow", true}});
  });
  s.stream("/events", [this](const ApiRequest&) {
    auto sent = std::make_shared<int>(0);
    return StreamNext([this, sent](std::stop_token stop) -> std::optional<std::string> {
      if (*sent == 2) {
        return std::nullopt;
      }
      while (!stop.stop_requested() && held_) {
        std::this_thread::sleep_for(5ms);
      }
      return "data: " + std::to_string((*sent)++) + "\n\n";
    });
  });
  s.start();
  client_ = std::make_unique<httplib::Client>("127.0.0.1", s.port());
}

TestHttpServer::~TestHttpServer() {
  hold(false);
  server_->stop();
}

void TestHttpServer::hold(bool held) {
  {
    const std::lock_guard lock(mutex_);
    held_ = held;
  }
  released_.notify_all();
}

}  // namespace horizon::daemon::api::testing
