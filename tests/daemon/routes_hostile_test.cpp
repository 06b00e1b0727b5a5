// The whole daemon (sequencer, lamps, store) under the hostile clients of
// issue 14: a cancel reaches a running capture through a siege, and the lamp
// that was on goes off.

#include <gtest/gtest.h>

#include <thread>

#include "horizon/sim/sim_relay_bank.hpp"
#include "hostile_client.hpp"
#include "routes_fixtures.hpp"

namespace horizon::daemon::testing {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;

bool any_lamp_on(const Daemon& daemon) {
  const std::vector<bool> contacts = daemon.sim()->relays->contacts();
  return std::find(contacts.begin(), contacts.end(), true) != contacts.end();
}

// Defect 2: during a capture, 16 slow clients made POST /cancel time out
// after 15 s, and the capture ran on.
TEST(RoutesHostile, ACancelThroughASiegeEndsTheCaptureWithItsLampOff) {
  DaemonUnderTest daemon([](config::RigConfig& rig, const std::filesystem::path&) {
    // A settle long enough that the cancel lands while a lamp is on.
    rig.timing.lamp_settle_ms = 400;
  });
  daemon.calibrate();
  const httplib::Result started = daemon.post("/sessions", R"({"name": "small-objects"})");
  ASSERT_EQ(started->status, 202) << started->body;
  const std::string id = body_of(started)["id"];
  const std::uint64_t prompt = daemon.wait_for_prompt(id);
  ASSERT_NE(prompt, 0U);
  ASSERT_EQ(daemon.post("/continue", json{{"prompt_id", prompt}}.dump())->status, 200);
  const auto deadline = std::chrono::steady_clock::now() + 30s;
  while (!any_lamp_on(daemon.daemon()) && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(2ms);
  }
  ASSERT_TRUE(any_lamp_on(daemon.daemon())) << "no lamp came on within 30 s";

  horizon::testing::SlowCrowd heads(daemon.port(), 64, horizon::testing::endless_head(), 200ms);
  horizon::testing::SlowCrowd silent(daemon.port(), 128, "", 0ms);
  std::this_thread::sleep_for(300ms);
  const horizon::testing::TimedReply cancelled =
      horizon::testing::timed_post(daemon.port(), "/cancel", "{}");
  ASSERT_EQ(cancelled.status(), 200) << cancelled.text;
  EXPECT_LT(cancelled.took, 1500ms) << "a liveness bound; docs/reliability.md has the latency";
  EXPECT_FALSE(any_lamp_on(daemon.daemon()))
      << "the cancel switches the lamps off before it answers";
  EXPECT_EQ(daemon.finish_job(id), "interrupted");
  EXPECT_FALSE(any_lamp_on(daemon.daemon()));
}

}  // namespace
}  // namespace horizon::daemon::testing
