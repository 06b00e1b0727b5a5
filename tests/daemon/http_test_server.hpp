#pragma once

// An HttpServer on loopback with a few made-up routes, for the HTTP layer's
// own tests (http_server_test.cpp, http_hostile_test.cpp): JSON, echo, errors,
// a route that blocks until released, and an event stream.

#include <httplib.h>

#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>

#include "horizon/daemon/api/http_server.hpp"

namespace horizon::daemon::api::testing {

class TestHttpServer {
 public:
  // Starts on a free port with `settings` (their port is ignored).
  explicit TestHttpServer(HttpSettings settings = {});
  ~TestHttpServer();

  HttpServer& server() { return *server_; }
  int port() const { return server_->port(); }
  httplib::Client& client() { return *client_; }

  // While held, every /events stream waits before each event and every
  // GET /slow waits until released.
  void hold(bool held);
  // How many GET /slow requests are inside their handler now.
  int slow_inside() const { return slow_inside_; }

 private:
  std::unique_ptr<HttpServer> server_;
  std::unique_ptr<httplib::Client> client_;
  std::atomic<bool> held_{false};
  std::atomic<int> slow_inside_{0};
  std::mutex mutex_;
  std::condition_variable released_;
};

}  // namespace horizon::daemon::api::testing
