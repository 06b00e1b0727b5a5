// Where the client finds horizond (--url, $HORIZON_URL, the default), the
// token file, and what a technician reads when nothing answers.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "client_fake_daemon.hpp"
#include "horizon/client/daemon_client.hpp"
#include "horizon/client/info.hpp"

namespace horizon::client {
namespace {

using ::testing::HasSubstr;

Environment environment(std::map<std::string, std::string> values) {
  return [values](const std::string& name) -> std::optional<std::string> {
    const auto it = values.find(name);
    if (it == values.end())
      return std::nullopt;
    return it->second;
  };
}

// A loopback port nobody listens on: bound, then let go.
int closed_port() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t length = sizeof address;
  EXPECT_EQ(bind(fd, reinterpret_cast<sockaddr*>(&address), length), 0);
  EXPECT_EQ(getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length), 0);
  close(fd);
  return ntohs(address.sin_port);
}

std::filesystem::path write_token_file(const std::string& text) {
  const auto file =
      std::filesystem::temp_directory_path() / ("horizon-client-token-" + std::to_string(getpid()));
  std::ofstream(file) << text;
  return file;
}

TEST(ClientEndpoint, UrlOptionBeatsTheEnvironmentWhichBeatsTheDefault) {
  const Environment env = environment({{"HORIZON_URL", "http://bench.local:9000/"}});
  EXPECT_EQ(resolve_endpoint({}, environment({})).url, "http://127.0.0.1:8470");
  EXPECT_EQ(resolve_endpoint({}, env).url, "http://bench.local:9000");
  EXPECT_EQ(resolve_endpoint({"http://[::1]:8471", std::nullopt}, env).url, "http://[::1]:8471");
}

TEST(ClientEndpoint, AUrlThatIsNotAnAddressIsRefusedWithItsSource) {
  try {
    resolve_endpoint({}, environment({{"HORIZON_URL", "127.0.0.1:8470/status"}}));
    FAIL() << "accepted a URL without a scheme";
  } catch (const ClientError& error) {
    EXPECT_THAT(error.what(), HasSubstr("$HORIZON_URL '127.0.0.1:8470/status'"));
    EXPECT_THAT(error.what(), HasSubstr("http://HOST:PORT"));
  }
}

TEST(ClientEndpoint, TheTokenComesFromTheFileTrimmedOptionFirst) {
  const auto file = write_token_file("  s3cret\n");
  const Environment env = environment({{"HORIZON_TOKEN_FILE", "/nonexistent/token"}});
  EXPECT_EQ(resolve_endpoint({std::nullopt, file.string()}, env).token, "s3cret");
  EXPECT_EQ(resolve_endpoint({}, environment({{"HORIZON_TOKEN_FILE", file.string()}})).token,
            "s3cret");
  EXPECT_EQ(resolve_endpoint({}, environment({})).token, "");
  try {
    resolve_endpoint({}, env);
    FAIL() << "an unreadable token file was ignored";
  } catch (const ClientError& error) {
    EXPECT_THAT(error.what(), HasSubstr("/nonexistent/token ($HORIZON_TOKEN_FILE)"));
  }
  std::filesystem::remove(file);
}

TEST(ClientEndpoint, NothingListeningSaysHorizondIsNotRunningThereAndHowToStartIt) {
  const std::string url = "http://127.0.0.1:" + std::to_string(closed_port());
  DaemonClient daemon(Endpoint{url, ""});
  std::ostringstream out, errors;
  EXPECT_EQ(run_status(daemon, false, out, errors), 1);
  EXPECT_EQ(out.str(), "");
  EXPECT_THAT(errors.str(), HasSubstr("horizond is not running at " + url));
  EXPECT_THAT(errors.str(), HasSubstr("horizond --config"));
  const std::string said = errors.str();
  EXPECT_EQ(std::count(said.begin(), said.end(), '\n'), 1) << "one line";
}

TEST(ClientEndpoint, HorizonUrlFromTheProcessEnvironmentIsWhereRequestsGo) {
  fakes::FakeDaemon fake;
  fake.status = {{"state", "idle"}, {"version", "9.9.9"}};
  ASSERT_EQ(setenv("HORIZON_URL", fake.url().c_str(), 1), 0);
  const Endpoint endpoint = resolve_endpoint({});
  unsetenv("HORIZON_URL");
  EXPECT_EQ(endpoint.url, fake.url());
  DaemonClient daemon(endpoint);
  std::ostringstream out, errors;
  EXPECT_EQ(run_status(daemon, false, out, errors), 0) << errors.str();
  EXPECT_EQ(fake.request_lines(), std::vector<std::string>{"GET /status"});
  EXPECT_THAT(out.str(), HasSubstr("9.9.9"));
}

TEST(ClientEndpoint, AnApiErrorIsTheDaemonsMessage) {
  fakes::FakeDaemon fake;
  fake.on_cancel = [](fakes::FakeDaemon&, const httplib::Request&, httplib::Response& reply) {
    fakes::FakeDaemon::reply_error(reply, 401, "unauthorized",
                                   "this request needs the daemon's bearer token");
  };
  DaemonClient daemon(Endpoint{fake.url(), ""});
  std::ostringstream out, errors;
  EXPECT_EQ(run_cancel(daemon, out, errors), 1);
  EXPECT_EQ(errors.str(), "horizon: this request needs the daemon's bearer token\n");
  try {
    daemon.post("/cancel");
    FAIL() << "no ApiFailure";
  } catch (const ApiFailure& failure) {
    EXPECT_EQ(failure.status(), 401);
    EXPECT_EQ(failure.code(), "unauthorized");
  }
}

TEST(ClientSessions, AnUnreadableSessionIsListedAndTheExitStatusSaysSo) {
  fakes::FakeDaemon fake;
  fake.sessions = nlohmann::json::parse(R"([
    {"id": "2026-12-15T020000-fine", "state": "complete", "created": "2026-12-15T02:00:00Z"},
    {"id": "2026-12-15T010000-bad", "state": "unreadable", "created": null,
     "problem": "sessions/2026-12-15T010000-bad/session.json cannot be read"}
  ])");
  DaemonClient daemon(Endpoint{fake.url(), ""});
  for (const bool as_json : {false, true}) {
    std::ostringstream out, errors;
    EXPECT_EQ(run_sessions(daemon, as_json, out, errors), kExitRecordsDamaged);
    EXPECT_THAT(out.str(), HasSubstr("2026-12-15T010000-bad"));
    EXPECT_THAT(out.str(), HasSubstr("2026-12-15T020000-fine"));
    EXPECT_EQ(errors.str(),
              "horizon: 1 unreadable (see NOTE): restore their files from a backup, or delete "
              "them with DELETE /sessions/ID\n");
  }
  fake.sessions.erase(1);
  std::ostringstream out, errors;
  EXPECT_EQ(run_sessions(daemon, false, out, errors), 0) << errors.str();
  EXPECT_EQ(errors.str(), "");
}

TEST(ClientCancel, CancelWhenNothingRunsIsNotAnError) {
  fakes::FakeDaemon fake;
  fake.on_cancel = [](fakes::FakeDaemon&, const httplib::Request&, httplib::Response& reply) {
    reply.set_content(R"({"cancelled": false})", "application/json");
  };
  DaemonClient daemon(Endpoint{fake.url(), ""});
  std::ostringstream out, errors;
  EXPECT_EQ(run_cancel(daemon, out, errors), 0) << errors.str();
  EXPECT_EQ(out.str(), "no job was running; every lamp is off\n");
  EXPECT_EQ(fake.request_lines(), std::vector<std::string>{"POST /cancel"});
}

}  // namespace
}  // namespace horizon::client
