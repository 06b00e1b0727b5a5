// The disk fills up during a capture (issue 14, defect 3). Whatever write
// fails (an image, session.json, the lamp ledger, the maps) the job ends
// failed with disk_full and a message the technician can act on, every lamp
// off, the session never left `capturing`, nothing stored lost or changed,
// no staging folder left; once space is freed, resume completes the session
// capturing only the images still missing.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "sequencer_fixtures.hpp"

namespace horizon::daemon::testing {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using ::testing::HasSubstr;
using ::testing::IsEmpty;
using ::testing::Not;

// target/<lamp>.png of a session, as the store writes it.
std::function<bool(const fs::path&)> target_image(const std::string& lamp) {
  return [lamp](const fs::path& file) {
    return file.parent_path().filename() == "target" && file.filename() == lamp + ".png";
  };
}

class SequencerDiskFull : public SequencerTest {
 protected:
  void SetUp() override {
    start();
    calibrate();
  }

  // Captures with the disk filling up where `fills_at` says; checks what
  // every disk-full job must end with, and returns the session.
  SessionInfo capture_filling_at(std::function<bool(const fs::path&)> fills_at) {
    writer_->fill_at(std::move(fills_at));
    const std::string id = capture();
    EXPECT_TRUE(writer_->full()) << "the disk never filled up";
    EXPECT_TRUE(all_lamps_off());
    const SequencerStatus status = sequencer().status();
    EXPECT_EQ(status.state, "idle");
    EXPECT_TRUE(status.last_job && status.last_job->state == kFailed);
    const SessionInfo info = store_->session(id);
    EXPECT_EQ(info.state, kFailed) << "never left capturing, even with session.json unwritable";
    EXPECT_TRUE(info.failure);
    if (info.failure) {
      EXPECT_EQ(info.failure->code, "disk_full") << info.failure->message;
      EXPECT_THAT(info.failure->message, HasSubstr("the disk is full"));
      EXPECT_THAT(info.failure->message,
                  HasSubstr("free some space (delete old sessions), then resume the session: "
                            "horizon resume " +
                            id));
      EXPECT_THAT(info.failure->message, Not(HasSubstr(dir_.path().string())));
    }
    const std::vector<Event> faults = events_of("fault");
    EXPECT_TRUE(!faults.empty() && faults.back().data.at("code") == "disk_full");
    EXPECT_THAT(hidden_entries(info.folder), IsEmpty());
    return info;
  }

  // Frees the space, resumes and checks that only `missing` lamps came on,
  // that the images stored before are unchanged, and that the session is complete.
  void resume_after_freeing_space(const SessionInfo& failed,
                                  const std::vector<std::string>& missing) {
    const auto before = captured_hashes(failed.folder);
    writer_->free_space();
    const Clock::time_point resumed = Clock::now();
    EXPECT_EQ(sequencer().resume(failed.id), failed.id);
    wait_idle();
    const SessionInfo info = store_->session(failed.id);
    ASSERT_EQ(info.state, kComplete) << (info.failure ? info.failure->message : "");
    std::vector<int> expected;
    for (const std::string& lamp : missing) {
      expected.push_back(channel_of(lamp));
    }
    EXPECT_EQ(channels_switched_on(resumed), expected) << "exactly the missing lamps";
    const auto after = captured_hashes(failed.folder);
    for (const auto& [file, hash] : before) {
      EXPECT_EQ(after.at(file), hash) << file << " changed";
    }
    EXPECT_TRUE(fs::exists(failed.folder / "maps/maps.json"));
    EXPECT_THAT(hidden_entries(failed.folder), IsEmpty());
    EXPECT_TRUE(all_lamps_off());
  }

  // What session.json on disk says (the store may hold a newer state in memory).
  static nlohmann::json on_disk(const SessionInfo& info) {
    return read_json(info.folder / "session.json");
  }

  // Staging folders and temporary files anywhere in the session folder.
  static std::vector<std::string> hidden_entries(const fs::path& folder) {
    std::vector<std::string> found;
    for (const auto& entry : fs::recursive_directory_iterator(folder)) {
      if (entry.path().filename().string().starts_with(".")) {
        found.push_back(entry.path().lexically_relative(folder).string());
      }
    }
    return found;
  }
};

TEST_F(SequencerDiskFull, AnImageThatCannotBeStoredFailsTheSessionAndResumeFinishesIt) {
  const SessionInfo failed = capture_filling_at(target_image("E"));
  EXPECT_THAT(failed.failure->message, HasSubstr("target/E.png of session " + failed.id));
  // Room for nothing, so the failure itself is held in memory until space is freed.
  EXPECT_EQ(on_disk(failed)["state"], "capturing");
  EXPECT_EQ(failed.missing.target, (std::vector<std::string>{"E", "SE", "S", "SW", "W", "NW"}));
  EXPECT_EQ(captured_hashes(failed.folder).size(), 3U);  // dark, N, NE
  resume_after_freeing_space(failed, {"E", "SE", "S", "SW", "W", "NW"});
}

TEST_F(SequencerDiskFull, TheFailureIsWrittenToDiskAsSoonAsThereIsRoom) {
  const SessionInfo failed = capture_filling_at(target_image("SE"));
  EXPECT_EQ(on_disk(failed)["state"], "capturing");
  writer_->free_space();
  EXPECT_EQ(store_->sessions().at(0).state, kFailed);  // any store call writes what it held
  EXPECT_EQ(on_disk(failed)["state"], "failed");
  EXPECT_EQ(on_disk(failed)["failure"]["code"], "disk_full");
}

TEST_F(SequencerDiskFull, SessionJsonThatCannotBeWrittenIsDiskFull) {
  bool seen_once = false;
  // The second write of session.json (the first makes the session): dark.png
  // is stored, its entry is not.
  const SessionInfo failed = capture_filling_at([&](const fs::path& file) {
    if (file.filename() != "session.json") {
      return false;
    }
    const bool fill = seen_once;
    seen_once = true;
    return fill;
  });
  EXPECT_THAT(failed.failure->message, HasSubstr("session.json of session " + failed.id));
  resume_after_freeing_space(failed, failed.missing.target);
}

TEST_F(SequencerDiskFull, ALampLedgerThatCannotBeWrittenIsDiskFullNotInternal) {
  const SessionInfo failed =
      capture_filling_at([](const fs::path& file) { return file.filename() == "lamps.json"; });
  EXPECT_THAT(failed.failure->message, HasSubstr("the lamp ledger lamps.json"));
  // The lamp-hours are kept in memory and written with the next lamp.
  const double hours_before = ledger_->usage("N").on_seconds;
  EXPECT_GT(hours_before, 0.0);
  resume_after_freeing_space(failed, failed.missing.target);
  EXPECT_GT(read_json(dir_.path() / "state/lamps.json")["lamps"]["N"]["on_seconds"].get<double>(),
            0.0);
}

TEST_F(SequencerDiskFull, MapsThatCannotBeWrittenLeaveNoStagingFolderAndResumeProcessesOnly) {
  const SessionInfo failed =
      capture_filling_at([](const fs::path& file) { return file.filename() == "preview.png"; });
  EXPECT_THAT(failed.failure->message, HasSubstr("maps/preview.png of session " + failed.id));
  EXPECT_TRUE(failed.missing.empty());
  EXPECT_FALSE(fs::exists(failed.folder / "maps"));
  resume_after_freeing_space(failed, {});
}

TEST_F(SequencerTest, ACalibrationOutOfRoomFailsDiskFullAndTheCurrentSetStays) {
  start();
  const std::string first = calibrate();
  writer_->fill_at([](const fs::path& file) {
    return file.parent_path().filename() == "white" && file.filename() == "E.png";
  });
  const std::string id = sequencer().start_calibration("no-room");
  wait_idle();
  EXPECT_TRUE(all_lamps_off());
  const CalibrationInfo info = store_->calibration(id);
  EXPECT_EQ(info.state, kFailed);
  ASSERT_TRUE(info.failure);
  EXPECT_EQ(info.failure->code, "disk_full") << info.failure->message;
  EXPECT_THAT(info.failure->message, HasSubstr("white/E.png of calibration " + id));
  EXPECT_THAT(info.failure->message, HasSubstr("free some space (delete old sessions), then "
                                               "calibrate again"));
  ASSERT_TRUE(store_->current_calibration());
  EXPECT_EQ(store_->current_calibration()->id, first);
}

}  // namespace
}  // namespace horizon::daemon::testing
