// The request rules of docs/api.md on the real process: the bearer token of
// api.token_file, the Host check against DNS rebinding, the body limit and
// id validation. Everything stays on loopback.

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>

#include "bench_daemon.hpp"
#include "bench_jobs.hpp"

namespace horizon::integration {
namespace {

using namespace std::chrono_literals;

constexpr const char* kToken = "integration-test-token-5f1c9a";

class ApiRules : public ::testing::Test {
 protected:
  static RigOptions with_token(const fs::path& token_file) {
    RigOptions options;
    options.token_file = token_file.string();
    return options;
  }

  ApiRules() : bench_(with_token(token_dir_.path() / "token")) {}

  void SetUp() override {
    std::ofstream(token_dir_.path() / "token") << kToken << "\n";
    fs::permissions(token_dir_.path() / "token", fs::perms::owner_read | fs::perms::owner_write);
    try {
      bench_.start();
    } catch (const std::exception& error) {
      FAIL() << error.what();  // a fatal failure in SetUp skips the test body
    }
  }

  std::string host() const { return "127.0.0.1:" + std::to_string(bench_.rig().port); }

  ScratchDir token_dir_{"horizon-it-token"};
  BenchDaemon bench_;
};

TEST_F(ApiRules, MutatingRoutesNeedTheTokenOfTheTokenFile) {
  const Reply without = bench_.api().post("/calibrations", {{"name", "no-token"}});
  EXPECT_EQ(without.status, 401) << without.body;
  EXPECT_EQ(without.code(), "unauthorized") << without.body;
  const auto challenge = without.headers.find("WWW-Authenticate");
  EXPECT_TRUE(challenge != without.headers.end() && challenge->second.rfind("Bearer", 0) == 0)
      << "401 without WWW-Authenticate: Bearer";

  const ApiClient wrong(bench_.rig().port, "not-the-token");
  EXPECT_EQ(wrong.post("/calibrations", {{"name", "wrong-token"}}).status, 401);
  EXPECT_EQ(wrong.del("/sessions/anything").status, 401);

  EXPECT_EQ(bench_.api().get("/status").status, 200) << "GET routes stay open";
  const ApiClient authorised(bench_.rig().port, kToken);
  const Reply started = authorised.post("/calibrations", {{"name", "with-token"}});
  EXPECT_EQ(started.status, 202) << started.body;
  const Reply cancelled = authorised.post("/cancel");
  EXPECT_GE(cancelled.status, 200) << cancelled.body;
  EXPECT_LT(cancelled.status, 300) << cancelled.body;
  EXPECT_EQ(bench_.stop(), 0) << bench_.daemon().output();
}

TEST_F(ApiRules, AForeignHostHeaderIsRefused) {
  const Reply foreign = bench_.api().get("/status", {{"Host", "attacker.example:8470"}});
  EXPECT_EQ(foreign.status, 403) << foreign.body;
  EXPECT_EQ(foreign.code(), "foreign_host") << foreign.body;
  EXPECT_EQ(bench_.api()
                .get("/status", {{"Host", "localhost:" + std::to_string(bench_.rig().port)}})
                .status,
            200);
  EXPECT_EQ(bench_.api().get("/status", {{"Host", host()}}).status, 200);
}

TEST_F(ApiRules, ATenMegabyteBodyIs413) {
  constexpr std::size_t kTenMB = 10 * 1024 * 1024;
  const std::string head =
      "POST /calibrations HTTP/1.1\r\nHost: " + host() + "\r\nAuthorization: Bearer " + kToken +
      "\r\nContent-Type: application/json\r\nContent-Length: " + std::to_string(kTenMB) +
      "\r\n\r\n";
  const RawReply reply = raw_request(bench_.rig().port, head, kTenMB);
  EXPECT_EQ(reply.status, 413) << reply.text.substr(0, 400);
  EXPECT_NE(reply.text.find("body_too_large"), std::string::npos) << reply.text.substr(0, 400);
  EXPECT_EQ(bench_.api().get("/status").status, 200) << "the daemon survives it";
}

TEST_F(ApiRules, PathTraversalInAnIdIs400) {
  const ApiClient authorised(bench_.rig().port, kToken);
  for (const char* path :
       {"/sessions/..%2F..%2Fetc%2Fpasswd", "/sessions/..", "/calibrations/..%2Fsessions",
        "/sessions/..%2Fcurrent-calibration/maps/maps.json"}) {
    const Reply reply = authorised.get(path);
    EXPECT_EQ(reply.status, 400) << path << ": " << reply.body;
    EXPECT_EQ(reply.code(), "invalid_id") << path << ": " << reply.body;
  }
  const Reply resume = authorised.post("/sessions/..%2F..%2Ftmp/resume");
  EXPECT_EQ(resume.status, 400) << resume.body;
  const Reply removed = authorised.del("/sessions/..%2Fcalibrations");
  EXPECT_EQ(removed.status, 400) << removed.body;
  const Reply malformed = authorised.post_text("/sessions", "{\"name\": ");
  EXPECT_EQ(malformed.status, 400) << malformed.body;
  EXPECT_EQ(malformed.code(), "malformed_json") << malformed.body;
}

// curl -X DELETE and httplib's Delete send no Content-Length when there is
// no body (RFC 9110 needs none); the 411 rule is for bodies that never end.
TEST_F(ApiRules, DeleteWithoutABodyNeedsNoContentLength) {
  const std::string head = "DELETE /sessions/no-such-session HTTP/1.1\r\nHost: " + host() +
                           "\r\nAuthorization: Bearer " + kToken + "\r\nConnection: close\r\n\r\n";
  const RawReply reply = raw_request(bench_.rig().port, head, 0);
  EXPECT_EQ(reply.status, 404) << reply.text;
  EXPECT_NE(reply.text.find("not_found"), std::string::npos) << reply.text;
}

// Beyond loopback without a token file, horizond refuses to start. The
// address is TEST-NET-1 (RFC 5737), never this machine's: nothing can
// listen there or be reached, whatever the daemon does.
TEST(ApiListen, BeyondLoopbackWithoutATokenFileIsRefused) {
  run_or_fail([&] {
    const ScratchDir dir("horizon-it-listen");
    const RigFiles rig = write_rig(dir.path(), RigOptions{});
    const ProgramRun run =
        run_program({horizond_binary().string(), "--config", rig.config.string(), "--state-dir",
                     rig.state_dir.string(), "--listen", "192.0.2.1:" + std::to_string(rig.port)},
                    30s);
    EXPECT_NE(run.exit_code, 0) << run.output;
    EXPECT_NE(run.output.find("token"), std::string::npos)
        << "the refusal should say a token file is needed:\n"
        << run.output;
  });
}

// Issue 14, defect 6: a token file others may read, a symbolic link to
// /etc/passwd and a token with an embedded newline used to start silently.
// horizond refuses each before it starts anything: exit 1 and one line that
// names the file and what to do.
TEST(ApiTokenFile, AnUnsafeTokenFileStopsTheStartInOneLine) {
  run_or_fail([&] {
    const ScratchDir dir("horizon-it-token-file");
    const fs::path token = dir.path() / "token";
    const auto refusal = [&](const std::string& why) {
      RigOptions options;
      options.token_file = token.string();
      const RigFiles rig = write_rig(dir.path(), options);
      const ProgramRun run =
          run_program({horizond_binary().string(), "--config", rig.config.string(), "--listen",
                       "127.0.0.1:" + std::to_string(rig.port)},
                      30s);
      EXPECT_EQ(run.exit_code, 1) << why << ":\n" << run.output;
      EXPECT_EQ(run.output.rfind("horizond: " + rig.config.string() + ": api.token_file: ", 0), 0U)
          << why << ":\n"
          << run.output;
      EXPECT_EQ(std::count(run.output.begin(), run.output.end(), '\n'), 1) << why << ": one line:\n"
                                                                           << run.output;
      return run.output;
    };
    std::ofstream(token) << kToken << "\n";
    fs::permissions(token, fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read |
                               fs::perms::others_read);
    EXPECT_NE(refusal("mode 0644").find("readable by other users (mode 0644): chmod 600"),
              std::string::npos);
    fs::permissions(token, fs::perms::group_write | fs::perms::others_write, fs::perm_options::add);
    EXPECT_NE(refusal("mode 0666").find("readable and writable by other users (mode 0666)"),
              std::string::npos);
    fs::remove(token);
    fs::create_symlink("/etc/passwd", token);
    EXPECT_NE(refusal("a link to /etc/passwd").find("is a symbolic link"), std::string::npos);
    fs::remove(token);
    std::ofstream(token) << "integration-test\ntoken-5f1c9a\n";
    fs::permissions(token, fs::perms::owner_read | fs::perms::owner_write);
    EXPECT_NE(refusal("an embedded newline").find("holds more than one line"), std::string::npos);
  });
}

}  // namespace
}  // namespace horizon::integration
