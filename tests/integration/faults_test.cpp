// The sim bench's faults through POST /sim/faults, each during a capture: the
// session ends failed with the fault's code and a message for the
// technician, every lamp is off, and every image session.json lists is on
// disk with its sha256.

#include <gtest/gtest.h>

#include "bench_daemon.hpp"
#include "bench_jobs.hpp"

namespace horizon::integration {
namespace {

using namespace std::chrono_literals;

struct FaultCase {
  std::string name;
  nlohmann::json faults;
  std::string code;         // the session's failure.code
  std::string message_has;  // a word the technician's message must hold
  std::string lamp;         // the fault event's lamp ("": not checked)
};

void PrintTo(const FaultCase& fault, std::ostream* out) {
  *out << fault.name;
}

class Faults : public ::testing::TestWithParam<FaultCase> {};

// The failed session as the API, the manifest and the board report it.
void expect_failed_cleanly(BenchDaemon& bench, const std::string& id, const FaultCase& fault) {
  const Reply session = bench.api().get("/sessions/" + id);
  ASSERT_EQ(session.status, 200) << session.body;
  EXPECT_EQ(session.json.value("state", ""), "failed") << session.body;
  EXPECT_EQ(session.json.value("failure", nlohmann::json::object()).value("code", ""), fault.code)
      << session.body;
  const nlohmann::json manifest = read_manifest(bench.session(id));
  EXPECT_EQ(manifest.value("state", ""), "failed") << manifest.dump(2);
  EXPECT_EQ(manifest.value("failure", nlohmann::json::object()).value("code", ""), fault.code);
  EXPECT_EQ(join_lines(manifest_mismatches(bench.session(id))), "");

  EXPECT_EQ(relay_state(bench.rig().relay_state), std::vector<bool>(8, false))
      << "the board's state file has a lamp on";
  const Reply relays = bench.api().get("/sim/relays");
  ASSERT_EQ(relays.status, 200) << relays.body;
  EXPECT_EQ(relays.json.value("contacts", nlohmann::json::array()), std::vector<bool>(8, false))
      << relays.body;
}

TEST_P(Faults, EndTheSessionFailedWithItsCodeAndEveryLampOff) {
  const FaultCase& fault = GetParam();
  run_or_fail([&] {
    BenchDaemon bench;
    bench.use_prepared_calibration();
    bench.start();
    const std::size_t from = bench.events().mark();
    const std::string id = start_capture(bench.api(), "fault");
    inject_faults(bench.api(), fault.faults);
    std::size_t cursor = from;
    EXPECT_EQ(answer_next_prompt(bench.api(), bench.events(), cursor), "place_target");

    const nlohmann::json done = wait_job_done(bench.events(), id, from);
    EXPECT_EQ(done.value("state", ""), "failed") << done;
    const nlohmann::json failure = done.value("failure", nlohmann::json::object());
    EXPECT_EQ(failure.value("code", ""), fault.code) << done;
    EXPECT_NE(failure.value("message", "").find(fault.message_has), std::string::npos)
        << "the message should name " << fault.message_has << ": " << done;
    const std::optional<Event> reported =
        bench.events().next([](const Event& event) { return event.type == "fault"; }, 0ms, &cursor);
    EXPECT_TRUE(reported && reported->data.value("code", "") == fault.code)
        << "no fault event with code " << fault.code << "; events:\n"
        << bench.events().describe();
    if (reported && !fault.lamp.empty()) {
      EXPECT_EQ(reported->data.value("lamp", ""), fault.lamp) << reported->data;
    }

    expect_failed_cleanly(bench, id, fault);
    EXPECT_EQ(bench.api().get("/status").status, 200);
    EXPECT_EQ(bench.stop(), 0) << bench.daemon().output();
  });
}

// RigOptions' frame_retries is 0: one timed-out frame is past the retries.
INSTANTIATE_TEST_SUITE_P(
    SimBench, Faults,
    ::testing::Values(
        FaultCase{"camera_timeout", {{"camera_timeouts", 1}}, "camera_timeout", "camera", ""},
        FaultCase{"dead_lamp", {{"dead_lamp", "NE"}}, "lamp_not_lighting", "NE", "NE"},
        // Every frame overexposed: the dark one has no light to saturate, N does.
        FaultCase{"saturation", {{"overexposed", 9}}, "saturated", "N", "N"},
        FaultCase{"relay_board_unplugged", {{"unplug_relays", true}}, "relay_fault", "relay", ""}),
    [](const ::testing::TestParamInfo<FaultCase>& param_info) { return param_info.param.name; });

// A rig whose relay board is not plugged in: horizond refuses to start,
// naming the board, rather than serving a bench that cannot switch its lamps.
TEST(BoardNotFound, HorizondExitsOneNamingTheBoard) {
  run_or_fail([&] {
    const ScratchDir dir("horizon-it-noboard");
    RigOptions options;
    options.relays_backend = "usb-hid";
    const RigFiles rig = write_rig(dir.path(), options);
    const ProgramRun run =
        run_program({horizond_binary().string(), "--config", rig.config.string(), "--state-dir",
                     rig.state_dir.string(), "--listen", "127.0.0.1:" + std::to_string(rig.port)},
                    30s);
    EXPECT_EQ(run.exit_code, 1) << run.output;
    EXPECT_NE(run.output.find("16c0:05df"), std::string::npos)
        << "the message should name the USB relay board (16c0:05df):\n"
        << run.output;
    // Not a timing measurement: a daemon that hangs on a missing board is the bug.
    EXPECT_LT(run.took, 10s) << run.output;
  });
}

}  // namespace
}  // namespace horizon::integration
