// horizond's HTTP layer on loopback: JSON routes and errors, the request rules
// (Host check, token, body limits, no chunked uploads, Content-Length), and
// event streams that never take every worker.

#include "horizon/daemon/api/http_server.hpp"

#include <gtest/gtest.h>
#include <httplib.h>

#include <thread>

#include "hostile_client.hpp"
#include "http_test_server.hpp"
#include "routes_fixtures.hpp"

namespace horizon::daemon::api {
namespace {

namespace testing = horizon::testing;

using namespace std::chrono_literals;

std::string raw_exchange(int port, const std::string& request) {
  return testing::timed_request(port, request, 3s).text;
}

class HttpServerTest : public ::testing::Test {
 protected:
  void start(HttpSettings settings = {}) {
    bench_ = std::make_unique<api::testing::TestHttpServer>(settings);
    server_ = &bench_->server();
    client_ = &bench_->client();
  }
  void hold_streams(bool held) { bench_->hold(held); }

  std::unique_ptr<api::testing::TestHttpServer> bench_;
  HttpServer* server_ = nullptr;
  httplib::Client* client_ = nullptr;
};

using horizon::daemon::testing::body_of;

TEST_F(HttpServerTest, ServesJsonRoutesWithCaptures) {
  start();
  const auto status = client_->Get("/status");
  ASSERT_TRUE(status);
  EXPECT_EQ(status->status, 200);
  EXPECT_EQ(status->get_header_value("Content-Type"), "application/json");
  EXPECT_EQ(body_of(status).at("state"), "idle");
  const auto session = client_->Get("/sessions/2026-12-14T103107-coin");
  EXPECT_EQ(body_of(session).at("id"), "2026-12-14T103107-coin");
}

TEST_F(HttpServerTest, ErrorsAreJsonWithStableCodes) {
  start();
  const auto missing = client_->Get("/no/such/thing");
  EXPECT_EQ(missing->status, 404);
  EXPECT_EQ(body_of(missing).at("code"), "no_such_route");
  const auto refused = client_->Get("/refuses");
  EXPECT_EQ(refused->status, 409);
  EXPECT_EQ(body_of(refused).at("code"), "busy");
  EXPECT_EQ(body_of(refused).at("message"), "a capture is running");
  const auto failed = client_->Get("/fails");
  EXPECT_EQ(failed->status, 500);
  EXPECT_EQ(body_of(failed).at("code"), "internal_error");
  // The server lives on after a handler threw.
  EXPECT_EQ(client_->Get("/status")->status, 200);
}

TEST_F(HttpServerTest, MalformedJsonIsA400) {
  start();
  const auto bad = client_->Post("/echo", "{\"name\": ", "application/json");
  EXPECT_EQ(bad->status, 400);
  EXPECT_EQ(body_of(bad).at("code"), "malformed_json");
  const auto good = client_->Post("/echo", "{\"name\": \"coin\"}", "application/json");
  EXPECT_EQ(good->status, 200);
  EXPECT_EQ(body_of(good).at("name"), "coin");
}

TEST_F(HttpServerTest, AForeignHostHeaderIsA403) {
  HttpSettings settings;
  settings.host_names = {"bench-1.lab"};
  start(settings);
  const std::string evil =
      raw_exchange(server_->port(),
                   "GET /status HTTP/1.1\r\nHost: evil.example:8470\r\nConnection: close\r\n\r\n");
  EXPECT_NE(evil.find("HTTP/1.1 403"), std::string::npos) << evil;
  EXPECT_NE(evil.find("foreign_host"), std::string::npos);
  const std::string named =
      raw_exchange(server_->port(),
                   "GET /status HTTP/1.1\r\nHost: BENCH-1.lab:8470\r\nConnection: close\r\n\r\n");
  EXPECT_NE(named.find("HTTP/1.1 200"), std::string::npos) << named;
}

TEST_F(HttpServerTest, MutatingRoutesNeedTheTokenWhenOneIsSet) {
  HttpSettings settings;
  settings.token = "s3cret-token";
  start(settings);
  EXPECT_EQ(client_->Get("/status")->status, 200) << "reading needs no token";
  const auto none = client_->Post("/echo", "{}", "application/json");
  EXPECT_EQ(none->status, 401);
  EXPECT_EQ(body_of(none).at("code"), "unauthorized");
  EXPECT_EQ(none->get_header_value("WWW-Authenticate"), "Bearer");
  client_->set_bearer_token_auth("wrong-token!");
  EXPECT_EQ(client_->Post("/echo", "{}", "application/json")->status, 401);
  client_->set_bearer_token_auth("s3cret-token");
  EXPECT_EQ(client_->Post("/echo", "{}", "application/json")->status, 200);
}

TEST_F(HttpServerTest, ListeningBeyondLoopbackWithoutATokenIsRefused) {
  HttpSettings settings;
  settings.listen_address = "0.0.0.0";
  EXPECT_THROW(HttpServer{settings}, std::invalid_argument);
  EXPECT_TRUE(is_loopback("127.0.0.1"));
  EXPECT_TRUE(is_loopback("::1"));
  EXPECT_TRUE(is_loopback("localhost"));
  EXPECT_FALSE(is_loopback("192.168.1.20"));
}

TEST_F(HttpServerTest, ABodyOverTheLimitIsA413BeforeItIsRead) {
  start();
  const std::string reply = raw_exchange(server_->port(),
                                         "POST /echo HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                                         "Content-Type: application/json\r\n"
                                         "Content-Length: 10485760\r\n\r\n{");
  EXPECT_NE(reply.find("HTTP/1.1 413"), std::string::npos) << reply;
  EXPECT_NE(reply.find("body_too_large"), std::string::npos);
}

TEST_F(HttpServerTest, APostWithoutContentLengthIsRefusedAtOnce) {
  start();
  const auto start_time = std::chrono::steady_clock::now();
  const std::string reply = raw_exchange(
      server_->port(), "POST /echo HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n{\"name\": \"coin\"}");
  EXPECT_NE(reply.find("HTTP/1.1 411"), std::string::npos) << reply;
  EXPECT_NE(reply.find("length_required"), std::string::npos);
  EXPECT_LT(std::chrono::steady_clock::now() - start_time, 3s) << "no worker waits for the body";
}

// curl -X DELETE and httplib's client send no Content-Length: the route still
// answers at once, with its captures, and still needs the token.
TEST_F(HttpServerTest, ADeleteWithoutContentLengthIsRoutedAtOnce) {
  HttpSettings settings;
  settings.token = "s3cret-token";
  start(settings);
  const auto start_time = std::chrono::steady_clock::now();
  const std::string refused =
      raw_exchange(server_->port(), "DELETE /sessions/s-1 HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n");
  EXPECT_NE(refused.find("HTTP/1.1 401"), std::string::npos) << refused;
  const std::string deleted = raw_exchange(server_->port(),
                                           "DELETE /sessions/s-1 HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                                           "Authorization: Bearer s3cret-token\r\n\r\n");
  EXPECT_NE(deleted.find("HTTP/1.1 200"), std::string::npos) << deleted;
  EXPECT_NE(deleted.find(R"("deleted":"s-1")"), std::string::npos) << deleted;
  const std::string unknown = raw_exchange(server_->port(),
                                           "DELETE /nothing/here HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                                           "Authorization: Bearer s3cret-token\r\n\r\n");
  EXPECT_NE(unknown.find("HTTP/1.1 404"), std::string::npos) << unknown;
  EXPECT_LT(std::chrono::steady_clock::now() - start_time, 3s) << "no worker waits for a body";
}

TEST_F(HttpServerTest, ChunkedUploadsAreRefused) {
  start();
  const std::string reply = raw_exchange(server_->port(),
                                         "POST /echo HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                                         "Transfer-Encoding: chunked\r\n\r\n2\r\n{}\r\n0\r\n\r\n");
  EXPECT_NE(reply.find("HTTP/1.1 411"), std::string::npos) << reply;
  EXPECT_NE(reply.find("chunked_body_refused"), std::string::npos);
}

TEST_F(HttpServerTest, StreamsServerSentEvents) {
  start();
  const auto events = client_->Get("/events");
  ASSERT_TRUE(events);
  EXPECT_EQ(events->status, 200);
  EXPECT_EQ(events->get_header_value("Content-Type"), "text/event-stream");
  EXPECT_EQ(events->get_header_value("Cache-Control"), "no-cache");
  EXPECT_EQ(events->body, "data: 0\n\ndata: 1\n\n");
}

TEST_F(HttpServerTest, StreamsBeyondTheLimitAreRefusedAndStatusStillAnswers) {
  HttpSettings settings;
  settings.max_streams = 2;
  settings.worker_threads = 6;
  start(settings);
  hold_streams(true);
  std::vector<std::jthread> listeners;
  for (int i = 0; i < 2; ++i) {
    listeners.emplace_back([port = server_->port()] {
      httplib::Client client("127.0.0.1", port);
      client.Get("/events");
    });
  }
  std::this_thread::sleep_for(200ms);  // both streams are open and held
  const auto third = client_->Get("/events");
  ASSERT_TRUE(third);
  EXPECT_EQ(third->status, 503);
  EXPECT_EQ(body_of(third).at("code"), "too_many_streams");
  for (int i = 0; i < 20; ++i) {
    const auto status = client_->Get("/status");
    ASSERT_TRUE(status);
    EXPECT_EQ(status->status, 200);
  }
  hold_streams(false);
}

TEST_F(HttpServerTest, StopEndsOpenStreams) {
  start();
  hold_streams(true);
  std::jthread listener([port = server_->port()] {
    httplib::Client client("127.0.0.1", port);
    client.Get("/events");
  });
  std::this_thread::sleep_for(100ms);
  const auto start_time = std::chrono::steady_clock::now();
  server_->stop();
  EXPECT_LT(std::chrono::steady_clock::now() - start_time, 5s);
}

TEST_F(HttpServerTest, APortInUseIsAClearError) {
  start();
  HttpSettings settings;
  settings.port = server_->port();
  HttpServer second(settings);
  try {
    second.start();
    FAIL() << "two servers on one port";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find(std::to_string(server_->port())), std::string::npos);
  }
}

}  // namespace
}  // namespace horizon::daemon::api
