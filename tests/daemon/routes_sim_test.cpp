// The sim bench's controls (/sim/faults, /sim/scene, /sim/relays) and 200
// concurrent status requests during a capture that must not change its timing.

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <thread>

#include "horizon/drivers/hardware_fault.hpp"
#include "horizon/sim/bench.hpp"
#include "horizon/sim/sim_relay_bank.hpp"
#include "routes_fixtures.hpp"

namespace horizon::daemon::testing {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;

TEST(RoutesSim, TheRelayLogShowsEverySwitchAndTheContacts) {
  DaemonUnderTest daemon;
  const json relays = body_of(daemon.get("/sim/relays"));
  EXPECT_EQ(relays["contacts"], json(std::vector<bool>(8, false)));
  ASSERT_FALSE(relays["log"].empty());  // the start-up all-off
  const json& first = relays["log"][0];
  EXPECT_EQ(first["on"], false);
  EXPECT_TRUE(first["applied"].get<bool>());
  const auto now_ms = std::chrono::duration_cast<std::chrono::milliseconds>(
                          std::chrono::steady_clock::now().time_since_epoch())
                          .count();
  EXPECT_LE(first["t_ms"].get<long long>(), now_ms);  // the daemon's steady clock
}

TEST(RoutesSim, ADeadLampFailsTheCaptureNamingItAndIsRepaired) {
  DaemonUnderTest daemon;
  daemon.calibrate();
  ASSERT_EQ(daemon.post("/sim/faults", R"({"dead_lamp": "SE"})")->status, 200);
  const httplib::Result started = daemon.post("/sessions", "{}");
  ASSERT_EQ(started->status, 202);
  const std::string id = body_of(started)["id"];
  EXPECT_EQ(daemon.finish_job(id), "failed");
  const json session = body_of(daemon.get("/sessions/" + id));
  EXPECT_EQ(session["state"], "failed");
  EXPECT_EQ(session["failure"]["code"], "lamp_not_lighting");
  EXPECT_NE(session["failure"]["message"].get<std::string>().find("SE"), std::string::npos);
  EXPECT_EQ(body_of(daemon.get("/sim/relays"))["contacts"], json(std::vector<bool>(8, false)));
  // Repaired, SE's bulb lights again when its relay closes.
  ASSERT_EQ(daemon.post("/sim/faults", R"({"repair": "SE"})")->status, 200);
  const api::SimControls& sim = *daemon.daemon().sim();
  constexpr int kSouthEast = 3;  // its channel and bench lamp on the standard rig
  sim.relays->set(kSouthEast, true);
  EXPECT_TRUE(sim.bench->lamps_lit().at(kSouthEast));
  sim.relays->set(kSouthEast, false);
}

TEST(RoutesSim, BadFaultsAreRefusedWithoutApplyingAny) {
  DaemonUnderTest daemon;
  expect_error(daemon.post("/sim/faults", R"({"dead_lamp": "NE", "meteor": 1})"), 400,
               "invalid_argument");
  expect_error(daemon.post("/sim/faults", R"({"dead_lamp": "Q"})"), 400, "invalid_argument");
  expect_error(daemon.post("/sim/faults", R"({"camera_timeouts": -2})"), 400, "invalid_argument");
  expect_error(daemon.post("/sim/faults", R"({"unplug_relays": "yes"})"), 400, "invalid_argument");
  expect_error(daemon.post("/sim/faults", "{}"), 400, "invalid_argument");
  // NE's bulb still lights: the refused body applied nothing.
  daemon.daemon().sim()->relays->set(1, true);
  EXPECT_TRUE(daemon.daemon().sim()->bench->lamps_lit().at(1));
  daemon.daemon().sim()->relays->set(1, false);
}

TEST(RoutesSim, AnUnpluggedBoardFailsEverySwitchUntilPluggedBackIn) {
  DaemonUnderTest daemon;
  sim::SimRelayBank& relays = *daemon.daemon().sim()->relays;
  ASSERT_EQ(daemon.post("/sim/faults", R"({"unplug_relays": true})")->status, 200);
  EXPECT_THROW(relays.set(2, true), drivers::HardwareFault);
  ASSERT_EQ(daemon.post("/sim/faults", R"({"unplug_relays": false})")->status, 200);
  relays.set(2, true);
  EXPECT_TRUE(relays.contacts().at(2));
  relays.all_off();
}

TEST(RoutesSim, TheRelayLogKeepsTheLastTenThousandCommands) {
  DaemonUnderTest daemon;
  sim::SimRelayBank& relays = *daemon.daemon().sim()->relays;
  for (int i = 0; i < 6000; ++i) {
    relays.set(3, true);
    relays.set(3, false);
  }
  const std::vector<sim::RelaySwitch> log = relays.log();
  ASSERT_EQ(log.size(), sim::SimRelayBank::kLogLimit);
  EXPECT_TRUE(log.front().on);  // the oldest kept: a switch-on of the loop
  EXPECT_FALSE(log.back().on);
  EXPECT_EQ(body_of(daemon.get("/sim/relays"))["log"].size(), sim::SimRelayBank::kLogLimit);
}

TEST(RoutesSim, TheSceneCanBeChangedToAPreset) {
  DaemonUnderTest daemon;
  const httplib::Result changed = daemon.post("/sim/scene", R"({"scene": "grooves"})");
  ASSERT_EQ(changed->status, 200) << changed->body;
  EXPECT_EQ(body_of(changed)["scene"], "grooves");
  EXPECT_EQ(daemon.daemon().sim()->bench->scene_name(), "grooves");
  // Nothing was placed: the operator still has to put the target down.
  EXPECT_EQ(daemon.daemon().sim()->bench->placed(), sim::Target::None);
  expect_error(daemon.post("/sim/scene", R"({"scene": "no-such-scene"})"), 400, "invalid_argument");
  expect_error(daemon.post("/sim/scene", R"({"name": "grooves"})"), 400, "invalid_argument");
}

// How long each lamp was on, per the relay board's log, from `from` on.
std::vector<double> on_durations_ms(const sim::SimRelayBank& relays,
                                    std::chrono::steady_clock::time_point from) {
  const std::vector<sim::RelaySwitch> log = relays.log();
  std::vector<double> durations;
  for (std::size_t i = 0; i < log.size(); ++i) {
    if (!log[i].on || log[i].time < from) {
      continue;
    }
    for (std::size_t j = i + 1; j < log.size(); ++j) {
      if (log[j].channel == log[i].channel && !log[j].on) {
        durations.push_back(
            std::chrono::duration<double, std::milli>(log[j].time - log[i].time).count());
        break;
      }
    }
  }
  return durations;
}

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return values.empty() ? 0.0 : values[values.size() / 2];
}

TEST(RoutesLoad, TwoHundredConcurrentStatusRequestsLeaveTheCaptureTimingAlone) {
  DaemonUnderTest daemon([](config::RigConfig& rig, const std::filesystem::path&) {
    rig.timing.lamp_settle_ms = 40;  // long enough that a disturbance would show
  });
  daemon.calibrate();
  const sim::SimRelayBank& relays = *daemon.daemon().sim()->relays;
  // The scene's renderer is built on its first frame: not in either measurement.
  daemon.daemon().sim()->bench->warm_up();

  // The baseline is a capture too: the scene renders while each lamp is on,
  // which a calibration's white reference does not compare with.
  const auto quiet_from = std::chrono::steady_clock::now();
  daemon.capture("quiet");
  const std::vector<double> quiet = on_durations_ms(relays, quiet_from);

  const auto loaded_from = std::chrono::steady_clock::now();
  const httplib::Result started = daemon.post("/sessions", R"({"name": "loaded"})");
  ASSERT_EQ(started->status, 202);
  const std::string id = body_of(started)["id"];
  ASSERT_NE(daemon.wait_for_prompt(id), 0U);
  ASSERT_EQ(daemon.post("/continue")->status, 200);
  constexpr int kThreads = 8;
  constexpr int kRequestsEach = 25;
  std::atomic<int> answered{0};
  std::atomic<int> refused{0};
  std::vector<std::thread> clients;
  for (int t = 0; t < kThreads; ++t) {
    clients.emplace_back([&] {
      auto client = daemon.client();
      // Spread over the capture (about 9 lamps x 50 ms), not all in its first lamp.
      for (int i = 0; i < kRequestsEach; ++i) {
        const httplib::Result result = client->Get("/status");
        (result && result->status == 200 ? answered : refused)++;
        std::this_thread::sleep_for(15ms);
      }
    });
  }
  for (std::thread& client : clients) {
    client.join();
  }
  EXPECT_EQ(daemon.finish_job(id), "complete");
  const std::vector<double> loaded = on_durations_ms(relays, loaded_from);

  EXPECT_EQ(answered.load(), kThreads * kRequestsEach);
  EXPECT_EQ(refused.load(), 0);
  ASSERT_EQ(quiet.size(), 8U);
  ASSERT_EQ(loaded.size(), 8U);
  // A generous tolerance: the machine is shared, only a systematic slow-down fails.
  const double ratio = median(loaded) / median(quiet);
  EXPECT_LT(ratio, 1.5) << "median on-time " << median(loaded) << " ms under load, "
                        << median(quiet) << " ms without";
  RecordProperty("on_time_ratio_loaded_over_quiet", std::to_string(ratio));
}

}  // namespace
}  // namespace horizon::daemon::testing
