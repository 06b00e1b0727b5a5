// The daemon whose lamp guardian dies: nothing would switch the lamps off if
// horizond died now, so the lamp guard switches every lamp off at once and
// locks them out until a restart, GET /status warns, new jobs are refused with
// `locked_out`, and a job that had a lamp on fails with that code. The
// guardian is a stand-in process holding its end of a real link.

#include <gtest/gtest.h>

#include <csignal>
#include <thread>

#include "horizon/daemon/all_off/guardian.hpp"
#include "horizon/daemon/sequencer.hpp"
#include "horizon/sim/sim_relay_bank.hpp"
#include "routes_fixtures.hpp"

namespace horizon::daemon::testing {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;

std::shared_ptr<Guardian> stand_in_guardian() {
  return Guardian::start("/bin/sh", {"sh", "-c", "printf A >&3; exec sleep 600"});
}

// Polls `done` until it holds or `timeout` passes.
template <class Condition>
bool eventually(Condition done, std::chrono::milliseconds timeout = 10s) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() >= deadline) {
      return false;
    }
    std::this_thread::sleep_for(2ms);
  }
  return true;
}

bool warns_of_the_guardian(const json& status) {
  for (const json& warning : status["warnings"]) {
    if (warning.get<std::string>().find("lamp guardian") != std::string::npos) {
      return true;
    }
  }
  return false;
}

TEST(GuardianLockout, ADeadGuardianLocksTheLampsOutAndStatusSaysWhy) {
  DaemonOptions options;
  options.guardian = stand_in_guardian();
  const pid_t pid = options.guardian->pid();
  DaemonUnderTest daemon({}, options);
  EXPECT_FALSE(warns_of_the_guardian(daemon.status())) << daemon.status()["warnings"];

  ASSERT_EQ(::kill(pid, SIGKILL), 0);
  ASSERT_TRUE(eventually([&] { return warns_of_the_guardian(daemon.status()); }))
      << daemon.status()["warnings"];
  const std::string warning = daemon.status()["warnings"][0];
  EXPECT_NE(warning.find("(pid " + std::to_string(pid) + ") was killed by signal 9"),
            std::string::npos)
      << warning;
  EXPECT_NE(warning.find("until horizond is restarted"), std::string::npos) << warning;

  expect_error(daemon.post("/calibrations", R"({"name": "after"})"), 409, "locked_out");
  EXPECT_TRUE(body_of(daemon.get("/calibrations"))["calibrations"].empty())
      << "a refused job leaves no calibration set behind";
}

TEST(GuardianLockout, ALampOnWhenTheGuardianDiesGoesOffAndItsJobFails) {
  DaemonOptions options;
  options.guardian = stand_in_guardian();
  const pid_t pid = options.guardian->pid();
  // A long settle keeps the first lamp on well past the deadline below, so
  // only the lock-out can have switched it off in time.
  DaemonUnderTest daemon(
      [](config::RigConfig& rig, const std::filesystem::path&) {
        rig.timing.lamp_settle_ms = 5000;
        rig.timing.max_lamp_on_ms = 15000;
      },
      options);
  sim::SimRelayBank& relays = *daemon.daemon().sim()->relays;
  const auto lamp_on = [&] {
    const std::vector<bool> contacts = relays.contacts();
    return std::find(contacts.begin(), contacts.end(), true) != contacts.end();
  };
  const std::string id = body_of(daemon.post("/calibrations"))["id"];
  ASSERT_NE(daemon.wait_for_prompt(id), 0U);
  ASSERT_EQ(daemon.post("/continue")->status, 200);
  ASSERT_TRUE(eventually(lamp_on, 30s)) << daemon.status().dump();

  ASSERT_EQ(::kill(pid, SIGKILL), 0);
  EXPECT_TRUE(eventually([&] { return !lamp_on(); }, 3s)) << "the lamp stayed on";
  EXPECT_EQ(daemon.finish_job(id), "failed");
  const json failure = daemon.status()["sequencer"]["last_job"]["failure"];
  EXPECT_EQ(failure["code"], "locked_out") << failure;
  EXPECT_NE(failure["message"].get<std::string>().find("lamp guardian"), std::string::npos)
      << failure;
  EXPECT_FALSE(lamp_on());
}

}  // namespace
}  // namespace horizon::daemon::testing
