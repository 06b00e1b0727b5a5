// horizond's HTTP layer against the clients of issue 14: bytes that are not
// UTF-8, slow and silent clients by the dozen, refused streams, loose framing,
// floods of connections and of slow requests. Each test is one of the issue's
// reproducers; the deadlines asserted are liveness bounds (a reply at all,
// well before the old server's 5-15 s), the latencies themselves are measured
// by tests/bench/http_siege (docs/reliability.md).

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <thread>

#include "hostile_client.hpp"
#include "http_test_server.hpp"

namespace horizon::daemon::api {
namespace {

using namespace std::chrono_literals;
using horizon::testing::RawConnection;
using horizon::testing::SlowCrowd;
using horizon::testing::timed_get;
using horizon::testing::timed_request;
using horizon::testing::TimedReply;
using TestServer = api::testing::TestHttpServer;

// A liveness bound for a reply on loopback: generous for a loaded CI machine
// and the sanitizer build, far below the 5 s the old server held a worker.
constexpr auto kPrompt = 1500ms;

std::string get_request(const std::string& target, const std::string& fields = "") {
  return "GET " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\n" + fields + "\r\n";
}

// The reply's body as JSON; a failure when it is not (or is not UTF-8, which
// nlohmann refuses).
nlohmann::json json_of(const TimedReply& reply) {
  const auto body = nlohmann::json::parse(reply.body(), nullptr, false);
  EXPECT_FALSE(body.is_discarded()) << "not JSON: " << reply.text;
  return body;
}

void expect_refusal(const TimedReply& reply, int status, const std::string& code) {
  EXPECT_EQ(reply.status(), status) << reply.text;
  EXPECT_EQ(json_of(reply).value("code", ""), code) << reply.text;
  EXPECT_NE(reply.text.find("Connection: close"), std::string::npos)
      << "every refusal closes the connection: " << reply.text;
}

void expect_status_answers(int port) {
  const TimedReply status = timed_get(port, "/status", 5s);
  EXPECT_EQ(status.status(), 200) << status.text;
  EXPECT_LT(status.took, kPrompt);
}

// Defect 1: the error handler echoed the path into JSON and dump() threw on
// invalid UTF-8, outside the server's try block: one GET aborted horizond.
TEST(HttpHostile, APathThatIsNotUtf8IsA400AndTheServerLivesOn) {
  TestServer bench;
  for (const std::string target : {"/x%ff", "/sim/relays%c3", "/sessions/%c3%28", "/x\xff"}) {
    const TimedReply reply = timed_request(bench.port(), get_request(target));
    expect_refusal(reply, 400, "invalid_path");
  }
  const TimedReply put = timed_request(
      bench.port(), "PUT /status%ff HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: 0\r\n\r\n");
  expect_refusal(put, 400, "invalid_path");
  expect_status_answers(bench.port());
}

TEST(HttpHostile, BytesThatAreNotUtf8ElsewhereGetAClearErrorNever500) {
  TestServer bench;
  const int port = bench.port();
  expect_refusal(timed_request(port, "GET /status HTTP/1.1\r\nHost: \xff\xfe\r\n\r\n"), 400,
                 "bad_host");
  expect_refusal(timed_request(port, get_request("/query?after=%ff")), 400, "invalid_argument");
  expect_refusal(timed_request(port,
                               "POST /echo HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                               "Content-Length: \xff\r\n\r\n"),
                 400, "bad_content_length");
  // A route that echoes a header into its message: the reply is still JSON.
  const TimedReply echoed =
      timed_request(port, get_request("/echo-header", "Last-Event-ID: 7\xff\xc3\r\n"));
  EXPECT_EQ(echoed.status(), 400) << echoed.text;
  EXPECT_NE(json_of(echoed).value("message", "").find("\xEF\xBF\xBD"), std::string::npos)
      << "invalid bytes become U+FFFD: " << echoed.text;
  const std::string body = "{\"name\": \"\xff\"}";
  const TimedReply post =
      timed_request(port, "POST /echo HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: " +
                              std::to_string(body.size()) + "\r\n\r\n" + body);
  expect_refusal(post, 400, "malformed_json");
  expect_status_answers(port);
}

// Defect 2: 16 clients sending a header byte a second took every worker.
TEST(HttpHostile, SlowHeadersByTheDozenDoNotDelayStatus) {
  TestServer bench;
  SlowCrowd crowd(bench.port(), 64, horizon::testing::endless_head(), 200ms);
  while (crowd.open() < 64) {
    std::this_thread::sleep_for(10ms);
  }
  for (int i = 0; i < 20; ++i) {
    expect_status_answers(bench.port());
  }
}

TEST(HttpHostile, SilentConnectionsByTheHundredDoNotDelayStatus) {
  TestServer bench;
  SlowCrowd crowd(bench.port(), 200, "", 0ms);
  while (crowd.open() < 200) {
    std::this_thread::sleep_for(10ms);
  }
  for (int i = 0; i < 20; ++i) {
    expect_status_answers(bench.port());
  }
}

// The head has a total deadline: a byte every 100 ms does not extend it.
TEST(HttpHostile, ASlowHeadEndsAtItsTotalDeadline) {
  HttpSettings settings;
  settings.head_timeout = 1s;
  TestServer bench(settings);
  RawConnection slow(bench.port());
  const std::string head = horizon::testing::endless_head();
  const auto start = std::chrono::steady_clock::now();
  std::string reply;
  for (std::size_t i = 0; i < head.size() && reply.empty(); ++i) {
    if (!slow.send(head.substr(i, 1))) {
      break;
    }
    reply = slow.read_reply(100ms);
  }
  const auto took = std::chrono::steady_clock::now() - start;
  EXPECT_NE(reply.find("HTTP/1.1 408"), std::string::npos) << reply;
  EXPECT_NE(reply.find("request_timeout"), std::string::npos) << reply;
  EXPECT_GE(took, 900ms);
  EXPECT_LT(took, 1s + kPrompt);
}

// A body of 40 bytes at one byte per 2 s held a worker 80 s.
TEST(HttpHostile, ASlowBodyEndsAtADeadlineInProportionToItsSize) {
  HttpSettings settings;
  settings.body_timeout = 1s;
  TestServer bench(settings);
  RawConnection slow(bench.port());
  ASSERT_TRUE(slow.send("POST /echo HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: 40\r\n\r\n{"));
  const auto start = std::chrono::steady_clock::now();
  std::string reply;
  for (int i = 0; i < 39 && reply.empty(); ++i) {
    slow.send(" ");
    reply = slow.read_reply(200ms);
  }
  const auto took = std::chrono::steady_clock::now() - start;
  EXPECT_NE(reply.find("HTTP/1.1 408"), std::string::npos) << reply;
  EXPECT_LT(took, 1s + kPrompt);
  expect_status_answers(bench.port());
}

// A refused stream kept its connection 5 s, so 30 attempts delayed /status 9.8 s.
TEST(HttpHostile, ARefusedStreamClosesAtOnceAndStatusStillAnswers) {
  HttpSettings settings;
  settings.max_streams = 1;
  TestServer bench(settings);
  bench.hold(true);
  RawConnection open_stream(bench.port());
  ASSERT_TRUE(open_stream.send(get_request("/events")));
  std::vector<RawConnection> refused;
  for (int i = 0; i < 30; ++i) {
    refused.emplace_back(bench.port());
    // Sends its request and never reads nor closes: the server must close.
    ASSERT_TRUE(refused.back().send(get_request("/events")));
  }
  expect_status_answers(bench.port());
  for (RawConnection& connection : refused) {
    const auto closed = connection.time_until_closed(kPrompt);
    ASSERT_TRUE(closed.has_value()) << "the server kept a refused stream's connection open";
  }
  const TimedReply more = timed_request(bench.port(), get_request("/events"));
  expect_refusal(more, 503, "too_many_streams");
}

TEST(HttpHostile, GarbageGetsItsRefusalAndTheSocketClosesAtOnce) {
  TestServer bench;
  RawConnection garbage(bench.port());
  ASSERT_TRUE(garbage.send("\x16\x03\x01 this is not HTTP\r\n\r\n"));
  const std::string reply = garbage.read_reply(kPrompt);
  EXPECT_NE(reply.find("HTTP/1.1 400"), std::string::npos) << reply;
  EXPECT_NE(reply.find("malformed_request"), std::string::npos) << reply;
  EXPECT_TRUE(garbage.time_until_closed(kPrompt).has_value());
}

// Defect 7: loose parsing.
TEST(HttpHostile, AHostMustBeOneWellFormedName) {
  HttpSettings settings;
  settings.host_names = {"bench-1.lab"};
  TestServer bench(settings);
  const int port = bench.port();
  expect_refusal(timed_request(port, "GET /status HTTP/1.1\r\nHost: [::1]evil.com\r\n\r\n"), 400,
                 "bad_host");
  expect_refusal(
      timed_request(port, "GET /status HTTP/1.1\r\nHost: 127.0.0.1\r\nHost: evil.com\r\n\r\n"), 400,
      "bad_host");
  expect_refusal(timed_request(port, "GET /status HTTP/1.1\r\n\r\n"), 400, "bad_host");
  expect_refusal(timed_request(port, "GET /status HTTP/1.1\r\nHost: 127.0.0.1:80x\r\n\r\n"), 400,
                 "bad_host");
  expect_refusal(timed_request(port, "GET /status HTTP/1.1\r\nHost: evil.com\r\n\r\n"), 403,
                 "foreign_host");
  EXPECT_EQ(timed_request(port, "GET /status HTTP/1.1\r\nHost: [::1]:8470\r\n\r\n").status(), 200);
  EXPECT_EQ(timed_request(port, "GET /status HTTP/1.1\r\nHost: Bench-1.LAB\r\n\r\n").status(), 200);
}

TEST(HttpHostile, AContentLengthMustBeOneNumberOfBytes) {
  TestServer bench;
  const auto post_with = [&](const std::string& fields) {
    return timed_request(
        bench.port(), "POST /echo HTTP/1.1\r\nHost: 127.0.0.1\r\n" + fields + "\r\n{\"a\": 12345}");
  };
  for (const std::string length : {"-1", "10abc", "+10", "0x10", "1e1", "10, 10"}) {
    const TimedReply reply = post_with("Content-Length: " + length + "\r\n");
    EXPECT_EQ(reply.status(), 400) << "Content-Length: " << length << "\n" << reply.text;
    EXPECT_EQ(json_of(reply).value("code", ""), "bad_content_length") << length;
  }
  expect_refusal(post_with("Content-Length: 12\r\nContent-Length: 12\r\n"), 400,
                 "bad_content_length");
  expect_refusal(post_with("Content-Length: 12\r\nContent-Length: 3\r\n"), 400,
                 "bad_content_length");
  expect_refusal(post_with("Content-Length: 12\r\nTransfer-Encoding: chunked\r\n"), 400,
                 "malformed_request");
  expect_refusal(post_with("Content-Length: 99999999999999999999999\r\n"), 400,
                 "bad_content_length");
  // White space around a field value is the field's syntax (RFC 9112 5.1),
  // not part of the number: this is a 12-byte body.
  const TimedReply spaced = post_with("Content-Length:   12  \r\n");
  EXPECT_EQ(spaced.status(), 200) << spaced.text;
  EXPECT_EQ(json_of(spaced).value("a", 0), 12345);
}

TEST(HttpHostile, HeadersAreBoundedInCountAndSize) {
  TestServer bench;
  std::string many;
  for (int i = 0; i < 101; ++i) {
    many += "X-" + std::to_string(i) + ": 1\r\n";
  }
  expect_refusal(timed_request(bench.port(), get_request("/status", many)), 431,
                 "headers_too_large");
  const std::string huge = "X-Big: " + std::string(17 * 1024, 'a') + "\r\n";
  expect_refusal(timed_request(bench.port(), get_request("/status", huge)), 431,
                 "headers_too_large");
  // A megabyte of headers is cut off at the limit, not read to its end.
  RawConnection flood(bench.port());
  flood.send("GET /status HTTP/1.1\r\nHost: 127.0.0.1\r\n");
  std::string reply;
  for (int i = 0; i < 1000 && flood.send(std::string(1000, 'a') + ": b\r\n"); ++i) {
  }
  reply = flood.read_reply(kPrompt);
  EXPECT_NE(reply.find("HTTP/1.1 431"), std::string::npos) << reply;
  expect_status_answers(bench.port());
}

TEST(HttpHostile, TargetsOtherThanAShortPathAreRefused) {
  TestServer bench;
  expect_refusal(timed_request(bench.port(), get_request("http://127.0.0.1/status")), 400,
                 "invalid_path");
  expect_refusal(timed_request(bench.port(), "OPTIONS * HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n"), 405,
                 "method_not_allowed");
  expect_refusal(timed_request(bench.port(), get_request("/x%zz")), 400, "invalid_path");
  expect_refusal(timed_request(bench.port(), get_request("/sessions/" + std::string(4000, 'a'))),
                 414, "uri_too_long");
  // Near the bound, a route's regex still runs over the whole path.
  const TimedReply long_id =
      timed_request(bench.port(), get_request("/sessions/" + std::string(2000, 'a')));
  EXPECT_EQ(long_id.status(), 200) << long_id.text.substr(0, 200);
}

// A new connection beyond the bound closes the oldest idle one.
TEST(HttpHostile, ConnectionsBeyondTheBoundCloseTheOldestIdleOne) {
  HttpSettings settings;
  settings.max_connections = 8;
  settings.max_connections_per_client = 8;
  TestServer bench(settings);
  std::vector<RawConnection> idle;
  for (int i = 0; i < 8; ++i) {
    idle.emplace_back(bench.port());
    std::this_thread::sleep_for(5ms);  // so their ages differ
  }
  expect_status_answers(bench.port());
  EXPECT_TRUE(idle.front().time_until_closed(kPrompt).has_value())
      << "the oldest idle connection made room";
  // A connection that sent its request is not idle: it gets its reply.
  bench.hold(true);
  std::vector<RawConnection> busy;
  for (int i = 0; i < 8; ++i) {
    busy.emplace_back(bench.port());
    busy.back().send(get_request("/slow"));
  }
  while (bench.slow_inside() < settings.worker_threads) {
    std::this_thread::sleep_for(5ms);
  }
  const TimedReply full = timed_get(bench.port(), "/status", kPrompt);
  bench.hold(false);
  EXPECT_EQ(full.status(), 503) << "every connection busy: " << full.text;
  for (RawConnection& connection : busy) {
    EXPECT_NE(connection.read_reply(5s).find("HTTP/1.1 200"), std::string::npos);
  }
}

TEST(HttpHostile, OneClientsConnectionsAreBoundedWithoutLockingItOut) {
  HttpSettings settings;
  settings.max_connections_per_client = 4;
  TestServer bench(settings);
  SlowCrowd crowd(bench.port(), 16, "", 0ms);
  std::this_thread::sleep_for(300ms);
  for (int i = 0; i < 10; ++i) {
    expect_status_answers(bench.port());
  }
  EXPECT_GT(crowd.closed_by_server(), 0) << "the crowd was held to its bound";
}

// The general lane full of slow handlers: status, on its own lane, answers.
TEST(HttpHostile, StatusAnswersWhileTheGeneralLaneIsFull) {
  HttpSettings settings;
  settings.worker_threads = 2;
  settings.max_queued_requests = 4;
  TestServer bench(settings);
  bench.hold(true);
  std::vector<RawConnection> slow;
  for (int i = 0; i < 6; ++i) {  // two inside, four queued
    slow.emplace_back(bench.port());
    slow.back().send(get_request("/slow"));
  }
  while (bench.slow_inside() < 2) {
    std::this_thread::sleep_for(5ms);
  }
  std::this_thread::sleep_for(200ms);  // the four others reach the queue
  for (int i = 0; i < 10; ++i) {
    expect_status_answers(bench.port());
  }
  const TimedReply refused = timed_get(bench.port(), "/slow", kPrompt);
  expect_refusal(refused, 503, "overloaded");
  bench.hold(false);
  for (RawConnection& connection : slow) {
    EXPECT_NE(connection.read_reply(5s).find("HTTP/1.1 200"), std::string::npos);
  }
}

TEST(HttpHostile, KeepAliveServesSeveralRequestsAndAnErrorCloses) {
  TestServer bench;
  RawConnection connection(bench.port());
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(connection.send(get_request("/status")));
    const std::string reply = connection.read_reply(kPrompt);
    EXPECT_NE(reply.find("HTTP/1.1 200"), std::string::npos) << reply;
  }
  ASSERT_TRUE(connection.send(get_request("/no/such/route")));
  EXPECT_NE(connection.read_reply(kPrompt).find("HTTP/1.1 404"), std::string::npos);
  EXPECT_TRUE(connection.time_until_closed(kPrompt).has_value());
}

TEST(HttpHostile, ExpectContinueIsMetAndOtherExpectationsRefused) {
  TestServer bench;
  RawConnection connection(bench.port());
  ASSERT_TRUE(
      connection.send("POST /echo HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: 2\r\n"
                      "Expect: 100-continue\r\n\r\n"));
  EXPECT_NE(connection.read_reply(kPrompt).find("HTTP/1.1 100 Continue"), std::string::npos);
  ASSERT_TRUE(connection.send("{}"));
  EXPECT_NE(connection.read_reply(kPrompt).find("HTTP/1.1 200"), std::string::npos);
  expect_refusal(timed_request(bench.port(),
                               "POST /echo HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                               "Content-Length: 2\r\nExpect: magic\r\n\r\n{}"),
                 417, "expectation_failed");
}

// The offline exchange (the fuzz target's way in) applies the same rules.
TEST(HttpHostile, TheOfflineExchangeAppliesEveryRule) {
  TestServer bench;
  HttpServer& server = bench.server();
  EXPECT_EQ(server.exchange_offline(get_request("/status")).rfind("HTTP/1.1 200", 0), 0u);
  EXPECT_NE(server.exchange_offline(get_request("/x%ff")).find("invalid_path"), std::string::npos);
  EXPECT_NE(server
                .exchange_offline("POST /echo HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                                  "Content-Length: 10\r\n\r\n{")
                .find("request_timeout"),
            std::string::npos);
  EXPECT_NE(server.exchange_offline("GET /sta").find("request_timeout"), std::string::npos);
  EXPECT_NE(server.exchange_offline(get_request("/events")).find("data: 0"), std::string::npos);
  const std::string echoed = server.exchange_offline(
      "POST /echo HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: 8\r\n\r\n{\"a\": 1}");
  EXPECT_NE(echoed.find("{\"a\":1}"), std::string::npos) << echoed;
}

}  // namespace
}  // namespace horizon::daemon::api
