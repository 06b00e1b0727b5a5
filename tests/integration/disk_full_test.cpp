// A state directory on a small tmpfs: with no room a session is refused (507
// disk_full) before a lamp goes on; when the disk fills during the capture
// the session fails with disk_full, lamps off, and nothing is listed that is
// not on disk. Mounting needs root; elsewhere the test skips, saying so.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "bench_daemon.hpp"
#include "bench_jobs.hpp"
#include "tmpfs_mount.hpp"

namespace horizon::integration {
namespace {

using namespace std::chrono_literals;

constexpr std::uintmax_t kMiB = 1024 * 1024;
// The store wants about 17 MB free for a 160x120 session (daemon/store/README.md).
constexpr std::uintmax_t kTmpfsSize = 40 * kMiB;

// horizond on the sim bench with its state directory on a small tmpfs.
class DiskFull : public ::testing::Test {
 protected:
  void SetUp() override {
    bench_ = std::make_unique<BenchDaemon>();
    tmpfs_ = std::make_unique<TmpfsMount>(bench_->rig().state_dir, kTmpfsSize);
    if (!tmpfs_->error().empty()) {
      GTEST_SKIP() << "cannot mount a tmpfs on " << bench_->rig().state_dir << ": "
                   << tmpfs_->error();
    }
    bench_->use_prepared_calibration();
    bench_->start();
  }

  std::unique_ptr<BenchDaemon> bench_;
  std::unique_ptr<TmpfsMount> tmpfs_;  // unmounted before the bench's folder goes
};

TEST_F(DiskFull, RefusesASessionWithoutRoomAndFailsOneThatRunsOutOfIt) {
  run_or_fail([&] {
    BenchDaemon& bench = *bench_;

    ASSERT_TRUE(tmpfs_->fill_leaving(1 * kMiB));
    const Reply refused = bench.api().post("/sessions", {{"name", "no-room"}});
    EXPECT_EQ(refused.status, 507) << refused.body;
    EXPECT_EQ(refused.code(), "disk_full") << refused.body;
    tmpfs_->free_filler();

    const std::size_t from = bench.events().mark();
    const std::string id = start_capture(bench.api(), "fills-up");
    // Room for session.json's rewrites, none for a frame.
    ASSERT_TRUE(tmpfs_->fill_leaving(48 * 1024));
    std::size_t cursor = from;
    EXPECT_EQ(answer_next_prompt(bench.api(), bench.events(), cursor), "place_target");
    const nlohmann::json done = wait_job_done(bench.events(), id, from);
    EXPECT_EQ(done.value("state", ""), "failed") << done;
    EXPECT_EQ(done.value("failure", nlohmann::json::object()).value("code", ""), "disk_full")
        << done;

    EXPECT_EQ(relay_state(bench.rig().relay_state), std::vector<bool>(8, false));
    EXPECT_EQ(sim_relays(bench.api()).contacts, std::vector<bool>(8, false));
    EXPECT_EQ(join_lines(manifest_mismatches(bench.session(id))), "");
    const Reply session = bench.api().get("/sessions/" + id);
    EXPECT_EQ(session.json.value("state", ""), "failed") << session.body;
    EXPECT_EQ(bench.stop(), 0) << bench.daemon().output();
  });
}

// Issue 14, defect 3: the disk fills up mid-capture with room for nothing,
// not even session.json's rewrite. The session must still be reported
// failed (disk_full), never `capturing`; once space is freed its failure
// reaches the disk, and resume completes it with only the missing images,
// the ones stored before unchanged.
TEST_F(DiskFull, ASessionOutOfRoomIsNeverLeftCapturingAndResumesOnceSpaceIsFreed) {
  run_or_fail([&] {
    BenchDaemon& bench = *bench_;

    const std::size_t from = bench.events().mark();
    const std::string id = start_capture(bench.api(), "no-room-at-all");
    std::size_t cursor = from;
    EXPECT_EQ(answer_next_prompt(bench.api(), bench.events(), cursor), "place_target");
    wait_progress_at_lamp(bench.events(), id, "E", from);
    ASSERT_TRUE(tmpfs_->fill_leaving(0));
    const nlohmann::json done = wait_job_done(bench.events(), id, from);
    const nlohmann::json failure = done.value("failure", nlohmann::json::object());
    EXPECT_EQ(done.value("state", ""), "failed") << done;
    EXPECT_EQ(failure.value("code", ""), "disk_full") << done;
    EXPECT_THAT(failure.value("message", ""), ::testing::HasSubstr("horizon resume " + id));
    EXPECT_THAT(failure.value("message", ""),
                ::testing::Not(::testing::HasSubstr(bench.rig().state_dir.string())));
    wait_idle_after(bench.api(), id);
    EXPECT_EQ(relay_state(bench.rig().relay_state), std::vector<bool>(8, false));
    EXPECT_EQ(sim_relays(bench.api()).contacts, std::vector<bool>(8, false));

    // What the API says, although session.json could not be rewritten.
    const Reply failed = bench.api().get("/sessions/" + id);
    EXPECT_EQ(failed.json.value("state", ""), "failed") << failed.body;
    EXPECT_EQ(read_manifest(bench.session(id)).value("state", ""), "capturing");

    tmpfs_->free_filler();
    bench.api().get("/sessions");  // the store writes what it held at its next call
    EXPECT_EQ(read_manifest(bench.session(id)).value("state", ""), "failed");
    EXPECT_EQ(join_lines(manifest_mismatches(bench.session(id))), "");
    const std::map<std::string, std::string> stored = target_checksums(bench.session(id));
    EXPECT_LT(stored.size(), 8U);

    const double resumed_at = steady_ms();
    const std::size_t again = bench.events().mark();
    resume_session(bench.api(), id);
    const JobOutcome outcome = run_job(bench.api(), bench.events(), id, again);
    EXPECT_EQ(outcome.done.value("state", ""), "complete") << outcome.done;
    EXPECT_EQ(join_lines(manifest_mismatches(bench.session(id))), "");
    const std::map<std::string, std::string> after = target_checksums(bench.session(id));
    for (const auto& [lamp, sha256] : stored) {
      EXPECT_EQ(after.at(lamp), sha256) << "target " << lamp << " changed";
    }
    int lamps_switched_on = 0;
    for (const RelaySwitchLog& entry : sim_relays(bench.api()).log) {
      lamps_switched_on += entry.on && entry.t_ms >= resumed_at ? 1 : 0;
    }
    EXPECT_EQ(lamps_switched_on, static_cast<int>(8 - stored.size())) << "only the missing lamps";
    EXPECT_FALSE(fs::exists(bench.session(id) / ".maps-staging"));
    EXPECT_TRUE(fs::exists(bench.session(id) / "maps/maps.json"));
    EXPECT_EQ(sim_relays(bench.api()).contacts, std::vector<bool>(8, false));
    EXPECT_EQ(bench.stop(), 0) << bench.daemon().output();
  });
}

}  // namespace
}  // namespace horizon::integration
