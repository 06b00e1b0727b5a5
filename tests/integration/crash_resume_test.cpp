// kill -9 during the fifth lamp (S): a real relay board outlives the process
// that switched it, so horizond's lamp guardian switches S off once horizond
// is gone (guardian_test.cpp measures how soon); a board still left with S on
// is switched off by `horizond --all-off` (systemd's ExecStopPost) and by the
// next start; the session is interrupted, resumes through the API and
// completes without rewriting a captured image, with the same maps as an
// uninterrupted run.
//
// The sim camera's noise depends on the seed, the bench's state (target, lamps
// lit, exposure) and how often this camera object has rendered that state
// (drivers/sim/src/sim_camera.cpp). Each state is rendered once per process
// here, so the restarted daemon's S..NW frames get the same noise as the
// uninterrupted run's, and the maps can be compared byte for byte.

#include <gtest/gtest.h>

#include <thread>

#include "bench_daemon.hpp"
#include "bench_jobs.hpp"
#include "prepared_bench.hpp"

namespace horizon::integration {
namespace {

using namespace std::chrono_literals;

constexpr int kChannelS = 4;  // config/rig.sim.json: lamp S on relay channel 4

std::vector<bool> only_on(int channel) {
  std::vector<bool> contacts(8, false);
  contacts[static_cast<std::size_t>(channel)] = true;
  return contacts;
}

// session.json lists `count` target images (it is rewritten atomically, so
// a read sees the old manifest or the new one).
bool wait_targets_listed(const fs::path& session, std::size_t count,
                         std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  do {
    try {
      const nlohmann::json manifest = read_manifest(session);
      if (manifest["images"].value("target", nlohmann::json::object()).size() >= count) {
        return true;
      }
    } catch (const std::exception&) {
      // not there yet
    }
    std::this_thread::sleep_for(2ms);
  } while (std::chrono::steady_clock::now() < deadline);
  return false;
}

TEST(CrashAndResume, KillDuringTheFifthLampThenResumeCompletesTheSameSession) {
  run_or_fail([&] {
    const PreparedBench& reference = prepared_bench();
    RigOptions options = reference.options;
    // The window to kill in, while S is on and settling: wide enough for
    // the progress event to arrive first even under the sanitizers.
    options.settle_ms = 400;
    BenchDaemon bench(options);
    bench.use_prepared_calibration();
    bench.start();

    const std::size_t from = bench.events().mark();
    const std::string id = start_capture(bench.api(), "crash");
    std::size_t cursor = from;
    EXPECT_EQ(answer_next_prompt(bench.api(), bench.events(), cursor), "place_target");
    // The sequencer reports the lamp before it switches it on; the board's
    // state file then shows the moment S is on.
    wait_progress_at_lamp(bench.events(), id, "S", from);
    ASSERT_TRUE(wait_relay_on(bench.rig().relay_state, kChannelS, 2s))
        << "lamp S did not go on within 2 s of its progress event; events:\n"
        << bench.events().describe();
    // The sequencer stores each image on a writer thread while the next lamp
    // settles: kill once SE's image is listed, still inside S's settle time.
    EXPECT_TRUE(wait_targets_listed(bench.session(id), 4, 300ms))
        << "the first four targets were not stored while S settled";
    EXPECT_EQ(bench.kill_hard(), -9);

    EXPECT_EQ(relay_state(bench.rig().relay_state), std::vector<bool>(8, false))
        << "the lamp guardian must switch lamp S off once horizond is killed:\n"
        << bench.daemon().output();
    const nlohmann::json killed = read_manifest(bench.session(id));
    EXPECT_EQ(killed.value("state", ""), "capturing");
    const std::map<std::string, std::string> before = target_checksums(bench.session(id));
    ASSERT_EQ(before.size(), 4u) << killed["images"];
    for (const char* lamp : {"N", "NE", "E", "SE"}) {
      EXPECT_TRUE(before.count(lamp)) << "target " << lamp << " is not in " << killed["images"];
    }
    EXPECT_EQ(join_lines(manifest_mismatches(bench.session(id))), "");

    // A board left with S on (as if the guardian had been killed too).
    write_relay_state(bench.rig().relay_state, only_on(kChannelS));
    const ProgramRun all_off = run_program(
        {horizond_binary().string(), "--all-off", "--config", bench.rig().config.string()}, 30s);
    EXPECT_EQ(all_off.exit_code, 0) << all_off.output;
    EXPECT_EQ(relay_state(bench.rig().relay_state), std::vector<bool>(8, false)) << all_off.output;

    // A board left with S on again (as if ExecStopPost never ran): the start switches it off.
    write_relay_state(bench.rig().relay_state, only_on(kChannelS));
    bench.change_options(reference.options);  // the settle time changes no image
    bench.start();
    EXPECT_EQ(relay_state(bench.rig().relay_state), std::vector<bool>(8, false))
        << "horizond started without switching every lamp off";
    const Reply session = bench.api().get("/sessions/" + id);
    ASSERT_EQ(session.status, 200) << session.body;
    EXPECT_EQ(session.json.value("state", ""), "interrupted") << session.body;

    const std::size_t resumed_from = bench.events().mark();
    EXPECT_EQ(resume_session(bench.api(), id), id);
    const JobOutcome resumed = run_job(bench.api(), bench.events(), id, resumed_from);
    EXPECT_EQ(resumed.done.value("state", ""), "complete") << resumed.done << "\n"
                                                           << bench.daemon().output();
    EXPECT_EQ(resumed.prompts, std::vector<std::string>{"place_target"});

    const std::map<std::string, std::string> after = target_checksums(bench.session(id));
    for (const auto& [lamp, sum] : before) {
      EXPECT_EQ(after.count(lamp) ? after.at(lamp) : "", sum)
          << "target " << lamp << " changed across the crash";
    }
    EXPECT_EQ(after, target_checksums(reference.session()))
        << "the resumed session's targets differ from the uninterrupted run's";
    EXPECT_EQ(join_lines(manifest_mismatches(bench.session(id))), "");
    const std::vector<std::string> differing =
        differing_files(reference.maps(), bench.session(id) / "maps", map_image_files());
    EXPECT_TRUE(differing.empty()) << "maps that differ from the uninterrupted run's:\n"
                                   << join_lines(differing);
    EXPECT_EQ(bench.stop(), 0) << bench.daemon().output();
  });
}

}  // namespace
}  // namespace horizon::integration
