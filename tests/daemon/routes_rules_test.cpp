// The rules every request passes, through the daemon's real routes: Host
// check, token, body size, ids that could leave the state directory, JSON.

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <fstream>
#include <thread>

#include "routes_fixtures.hpp"

namespace horizon::daemon::testing {
namespace {

using nlohmann::json;

class RoutesRules : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { daemon_ = new DaemonUnderTest(); }
  static void TearDownTestSuite() {
    delete daemon_;
    daemon_ = nullptr;
  }
  static DaemonUnderTest& daemon() { return *daemon_; }

 private:
  static DaemonUnderTest* daemon_;
};

DaemonUnderTest* RoutesRules::daemon_ = nullptr;

TEST_F(RoutesRules, AForeignHostIsA403) {
  const httplib::Result result =
      daemon().client()->Get("/status", httplib::Headers{{"Host", "evil.example:8470"}});
  expect_error(result, 403, "foreign_host");
}

// Sends the whole body from a thread of its own while this one reads the
// reply: the server answers from the headers and then closes, so a client
// that only wrote would never see the 413.
std::string post_huge_body(int port, const std::string& path, std::size_t bytes) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<std::uint16_t>(port));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  timeval timeout{10, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) {
    ::close(fd);
    return "";
  }
  std::thread writer([fd, &path, bytes] {
    const std::string head =
        "POST " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\n" +
        "Content-Type: application/json\r\nContent-Length: " + std::to_string(bytes) + "\r\n\r\n";
    ::send(fd, head.data(), head.size(), MSG_NOSIGNAL);
    const std::string chunk(64 * 1024, 'x');
    for (std::size_t sent = 0; sent < bytes; sent += chunk.size()) {
      if (::send(fd, chunk.data(), chunk.size(), MSG_NOSIGNAL) <= 0) {
        break;  // the server closed: it has answered
      }
    }
  });
  std::string reply;
  char buffer[4096];
  while (reply.find('}') == std::string::npos) {
    const ssize_t got = ::recv(fd, buffer, sizeof buffer, 0);
    if (got <= 0) {
      break;
    }
    reply.append(buffer, static_cast<std::size_t>(got));
  }
  ::shutdown(fd, SHUT_RDWR);
  writer.join();
  ::close(fd);
  return reply;
}

TEST_F(RoutesRules, ATenMegabyteBodyIsA413) {
  const std::string reply = post_huge_body(daemon().port(), "/sessions", 10 * 1024 * 1024);
  EXPECT_NE(reply.find("HTTP/1.1 413"), std::string::npos) << reply;
  EXPECT_NE(reply.find("body_too_large"), std::string::npos) << reply;
  EXPECT_EQ(daemon().status()["sequencer"]["state"], "idle");
  EXPECT_EQ(body_of(daemon().get("/sessions"))["sessions"].size(), 0U);
}

TEST_F(RoutesRules, MalformedJsonIsA400) {
  expect_error(daemon().post("/calibrations", "{\"name\": "), 400, "malformed_json");
  expect_error(daemon().post("/calibrations", R"({"name": 5})"), 400, "invalid_argument");
}

// A number beyond a double answered 500 (nlohmann's out_of_range escaped), and
// nesting 100,000 deep recursed without bound (issue 14, defects 4 and 5).
TEST_F(RoutesRules, HostileJsonIsA400SayingWhereAndWhy) {
  const httplib::Result huge = daemon().post("/continue", R"({"prompt_id":1e400})");
  expect_error(huge, 400, "malformed_json");
  EXPECT_EQ(body_of(huge)["message"],
            "the request body is invalid JSON at line 1, column 14: the number 1e400 is too "
            "large (numbers must lie between -1.8e308 and 1.8e308)");
  // As deep as the 64 KiB body limit allows.
  const httplib::Result deep =
      daemon().post("/calibrations", std::string(30000, '[') + std::string(30000, ']'));
  expect_error(deep, 400, "malformed_json");
  EXPECT_EQ(body_of(deep)["message"],
            "the request body is invalid JSON at line 1, column 65: arrays and objects nested "
            "deeper than 64 levels");
  EXPECT_EQ(daemon().status()["sequencer"]["state"], "idle");
}

TEST_F(RoutesRules, IdsThatCouldLeaveTheStateDirectoryAreA400) {
  for (const std::string path : {"/sessions/..%2F..%2Fetc", "/sessions/../../etc/passwd",
                                 "/sessions/..", "/sessions/%2E%2E/maps/maps.json",
                                 "/calibrations/..%2Fsessions", "/sessions/a..b/preview.png"}) {
    SCOPED_TRACE(path);
    expect_error(daemon().get(path), 400, "invalid_id");
  }
  expect_error(daemon().post("/sessions/..%2Fx/resume"), 400, "invalid_id");
  expect_error(daemon().del("/sessions/..%2Fx"), 400, "invalid_id");
}

TEST_F(RoutesRules, AnUnknownSessionOrCalibrationIsA404) {
  expect_error(daemon().get("/sessions/2026-01-01T000000-nothing"), 404, "not_found");
  expect_error(daemon().get("/calibrations/2026-01-01T000000-nothing"), 404, "not_found");
  expect_error(daemon().post("/sessions/2026-01-01T000000-nothing/resume"), 404, "not_found");
  expect_error(daemon().post("/sessions/2026-01-01T000000-nothing/cancel"), 404, "not_found");
  expect_error(daemon().del("/sessions/2026-01-01T000000-nothing"), 404, "not_found");
  expect_error(daemon().get("/sessions/2026-01-01T000000-nothing/relight?azimuth=0&elevation=30"),
               404, "not_found");
}

TEST_F(RoutesRules, ContinueWithoutAPromptIsA409AndCancelWhenIdleIsHarmless) {
  expect_error(daemon().post("/continue"), 409, "no_prompt");
  expect_error(daemon().post("/continue", R"({"prompt_id": 99})"), 409, "no_prompt");
  expect_error(daemon().post("/continue", R"({"prompt_id": "x"})"), 400, "invalid_argument");
  const httplib::Result cancel = daemon().post("/cancel");
  ASSERT_TRUE(cancel);
  EXPECT_EQ(cancel->status, 200);
  EXPECT_EQ(body_of(cancel)["cancelled"], false);
}

TEST_F(RoutesRules, ACaptureWithoutCalibrationIsA409) {
  expect_error(daemon().post("/sessions", R"({"name": "first"})"), 409, "no_calibration");
  EXPECT_EQ(body_of(daemon().get("/sessions"))["sessions"].size(), 0U);
}

TEST_F(RoutesRules, EmptyListsAndAnIdleStatus) {
  EXPECT_EQ(body_of(daemon().get("/calibrations"))["calibrations"], json::array());
  const json status = daemon().status();
  EXPECT_EQ(status["sequencer"]["state"], "idle");
  EXPECT_TRUE(status["calibration"].is_null());
  ASSERT_EQ(status["lamps"].size(), 8U);
  EXPECT_EQ(status["lamps"][1]["name"], "NE");
  EXPECT_EQ(status["lamps"][1]["channel"], 1);
  EXPECT_EQ(status["lamps"][1]["on"], false);
  EXPECT_EQ(status["lamps"][1]["past_rated_life"], false);
  EXPECT_TRUE(status["warnings"].is_array());
  EXPECT_FALSE(status["version"].get<std::string>().empty());
}

TEST_F(RoutesRules, AnUnknownRouteIsA404) {
  expect_error(daemon().get("/nothing-here"), 404, "no_such_route");
}

TEST(RoutesToken, AMutatingRouteWithoutTheTokenIsA401) {
  DaemonUnderTest daemon([](config::RigConfig& rig, const std::filesystem::path& dir) {
    std::ofstream(dir / "token") << "s3cret-bench-token\n";
    // The daemon refuses a token file other users can read (token_file_test.cpp).
    std::filesystem::permissions(dir / "token", std::filesystem::perms::owner_read);
    rig.api.token_file = (dir / "token").string();
  });
  expect_error(daemon.post("/calibrations"), 401, "unauthorized");
  EXPECT_EQ(daemon.post("/calibrations")->get_header_value("WWW-Authenticate"), "Bearer");
  auto wrong = daemon.client();
  wrong->set_bearer_token_auth("not-the-token");
  expect_error(wrong->Post("/cancel", "{}", "application/json"), 401, "unauthorized");
  // GET stays open; with the token a POST goes through.
  EXPECT_EQ(daemon.get("/status")->status, 200);
  auto right = daemon.client();
  right->set_bearer_token_auth("s3cret-bench-token");
  const httplib::Result cancel = right->Post("/cancel", "{}", "application/json");
  ASSERT_TRUE(cancel);
  EXPECT_EQ(cancel->status, 200) << cancel->body;
}

TEST(RoutesToken, AnUnreadableTokenFileStopsTheStartNamingIt) {
  try {
    DaemonUnderTest daemon([](config::RigConfig& rig, const std::filesystem::path& dir) {
      rig.api.token_file = (dir / "no-such-token").string();
    });
    FAIL() << "the daemon started without its token";
  } catch (const StartupFailure& failure) {
    EXPECT_NE(std::string(failure.what()).find("api.token_file"), std::string::npos);
    EXPECT_NE(std::string(failure.what()).find("no-such-token"), std::string::npos);
  }
}

}  // namespace
}  // namespace horizon::daemon::testing
