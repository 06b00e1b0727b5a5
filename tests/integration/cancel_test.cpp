// POST /cancel while a lamp is on: every lamp is off within 100 ms of the
// request, judged by the sim board's own switch log, and the session is left
// interrupted (resumable) with every listed image on disk.
//
// Clock: the log's t_ms is the daemon's std::chrono::steady_clock, which on
// Linux is CLOCK_MONOTONIC, one clock for every process on the machine; the
// test's steady_clock readings are on the same clock. The test checks that
// assumption against the daemon's start-up all-off before relying on it.
// t_ms comes in whole milliseconds (truncated), so a switch in the same
// millisecond as the cancel can read up to 1 ms before it.

#include <gtest/gtest.h>

#include <thread>

#include "bench_daemon.hpp"
#include "bench_jobs.hpp"

namespace horizon::integration {
namespace {

using namespace std::chrono_literals;

constexpr int kChannelNE = 1;
constexpr double kCancelLimitMs = 100.0;

// The contacts at time `t_ms`, replaying the log from all off.
std::vector<bool> contacts_at(const SimRelays& relays, double t_ms) {
  std::vector<bool> contacts(relays.contacts.size(), false);
  for (const RelaySwitchLog& entry : relays.log) {
    if (entry.t_ms <= t_ms && entry.applied) {
      contacts.at(static_cast<std::size_t>(entry.channel)) = entry.on;
    }
  }
  return contacts;
}

std::string describe_log(const SimRelays& relays, double origin_ms) {
  std::string text;
  for (const RelaySwitchLog& entry : relays.log) {
    text += "  " + std::to_string(entry.t_ms - origin_ms) + " ms: channel " +
            std::to_string(entry.channel) + (entry.on ? " on" : " off") +
            (entry.applied ? "" : " (not applied)") + "\n";
  }
  return text;
}

TEST(Cancel, MidLampSwitchesEveryLampOffWithin100MsAndInterruptsTheSession) {
  run_or_fail([&] {
    RigOptions options;
    options.settle_ms = 300;  // the cancel lands while NE settles
    BenchDaemon bench(options);
    bench.use_prepared_calibration();
    bench.start();

    const std::size_t from = bench.events().mark();
    const std::string id = start_capture(bench.api(), "cancelled");
    std::size_t cursor = from;
    EXPECT_EQ(answer_next_prompt(bench.api(), bench.events(), cursor), "place_target");
    ASSERT_TRUE(wait_relay_on(bench.rig().relay_state, kChannelNE, 60s))
        << "lamp NE never went on; events:\n"
        << bench.events().describe();
    std::this_thread::sleep_for(50ms);

    const double cancel_ms = steady_ms();
    const Reply cancel = bench.api().post("/cancel");
    EXPECT_GE(cancel.status, 200) << cancel.body << cancel.error;
    EXPECT_LT(cancel.status, 300) << cancel.body;
    const nlohmann::json done = wait_job_done(bench.events(), id, from);
    EXPECT_EQ(done.value("state", ""), "interrupted") << done;

    const SimRelays relays = sim_relays(bench.api());
    EXPECT_EQ(relays.contacts, std::vector<bool>(8, false));
    ASSERT_FALSE(relays.log.empty());
    const double start_ms = steady_ms(bench.daemon().started_at());
    ASSERT_GE(relays.log.front().t_ms, start_ms - 1.0)
        << "the relay log's t_ms is not on this machine's CLOCK_MONOTONIC (the daemon started at "
        << start_ms << " ms, its first switch says " << relays.log.front().t_ms << " ms)";
    ASSERT_LE(relays.log.back().t_ms, steady_ms() + 1.0);

    const std::string log = describe_log(relays, cancel_ms);
    EXPECT_TRUE(contacts_at(relays, cancel_ms - 1.0)[kChannelNE])
        << "NE was not on when the cancel was sent; log relative to the cancel:\n"
        << log;
    EXPECT_EQ(contacts_at(relays, cancel_ms + kCancelLimitMs), std::vector<bool>(8, false))
        << "lamps still on 100 ms after the cancel; log relative to the cancel:\n"
        << log;

    for (const RelaySwitchLog& entry : relays.log) {
      if (entry.t_ms >= cancel_ms - 1.0 &&
          contacts_at(relays, entry.t_ms) == std::vector<bool>(8, false)) {
        // What was measured, for the record (the assertion is the one above).
        ::testing::Test::RecordProperty(
            "lamps_off_within_ms_of_cancel",
            std::to_string(std::max(0.0, entry.t_ms + 1.0 - cancel_ms)));
        break;
      }
    }

    const Reply session = bench.api().get("/sessions/" + id);
    EXPECT_EQ(session.json.value("state", ""), "interrupted") << session.body;
    EXPECT_EQ(read_manifest(bench.session(id)).value("state", ""), "interrupted");
    EXPECT_EQ(join_lines(manifest_mismatches(bench.session(id))), "");
    EXPECT_EQ(bench.stop(), 0) << bench.daemon().output();
  });
}

}  // namespace
}  // namespace horizon::integration
