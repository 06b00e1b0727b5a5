// Crashes in the middle of a write: the temporary file was written but never
// renamed. The old file (or none) must be what is there afterwards.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "horizon/daemon/store/session_store.hpp"
#include "horizon/pipeline/io/atomic_file.hpp"
#include "store_fixtures.hpp"

namespace horizon::daemon {
namespace {

namespace fs = std::filesystem;
using namespace horizon::daemon::testing;
using ::testing::ElementsAre;
using ::testing::IsEmpty;
using ::testing::UnorderedElementsAre;

class StoreAtomicWrites : public ::testing::Test {
 protected:
  void SetUp() override {
    store_ = SessionStore::open(dir_.path(), fakes_.options());
    make_calibration(*store_);
    id_ = store_->create_session(session_request()).id;
    store_->write_session_image(id_, ImageSlot::target("N"), frame(1));
    store_->interrupt_session(id_);
  }

  fs::path folder() const { return dir_.path() / "sessions" / id_; }
  void reopen() {
    store_.reset();
    store_ = SessionStore::open(dir_.path(), fakes_.options());
  }

  ScratchDir dir_;
  Fakes fakes_;
  std::unique_ptr<SessionStore> store_;
  std::string id_;
};

// The names pipeline::write_file_atomically gives its temporary files.
TEST_F(StoreAtomicWrites, AManifestRenameThatNeverHappenedLeavesTheOldManifest) {
  const std::string old_text = read_text(folder() / "session.json");
  write_text(folder() / ".session.json.tmp-4242-0", "{\"format\": \"horizon-session/1\", \"id\"");
  reopen();
  EXPECT_EQ(read_text(folder() / "session.json"), old_text);
  EXPECT_THAT(store_->recovery().removed_temporary,
              ElementsAre("sessions/" + id_ + "/.session.json.tmp-4242-0"));
  EXPECT_FALSE(fs::exists(folder() / ".session.json.tmp-4242-0"));
}

TEST_F(StoreAtomicWrites, AnImageRenameThatNeverHappenedLeavesNoImageAndItCanBeCaptured) {
  const std::string png = read_text(folder() / "target/N.png");
  write_text(folder() / "target/.NE.png.tmp-4242-3", png.substr(0, png.size() / 2));
  reopen();
  EXPECT_FALSE(fs::exists(folder() / "target/.NE.png.tmp-4242-3"));
  EXPECT_FALSE(fs::exists(folder() / "target/NE.png"));
  EXPECT_EQ(store_->resume_session(id_).missing.target.front(), "NE");
  EXPECT_NO_THROW(store_->write_session_image(id_, ImageSlot::target("NE"), frame(2)));
}

TEST_F(StoreAtomicWrites, AReplacedFileIsEitherTheOldOrTheNewOneNeverAMix) {
  // What the store relies on from pipeline io: a failed replacement leaves the old bytes.
  const fs::path file = folder() / "notes.txt";
  pipeline::write_file_atomically(file, std::string_view("old"));
  fs::create_directory(folder() / "blocker");
  write_text(folder() / "blocker/x", "x");
  EXPECT_ANY_THROW(pipeline::write_file_atomically(folder() / "blocker", std::string_view("new")));
  pipeline::write_file_atomically(file, std::string_view("new"));
  EXPECT_EQ(read_text(file), "new");
  reopen();
  EXPECT_THAT(store_->recovery().removed_temporary, IsEmpty());
}

TEST_F(StoreAtomicWrites, HalfBuiltAndHalfDeletedFoldersAreRemoved) {
  fs::create_directories(dir_.path() / "sessions/.new-2026-12-14T110000-x/white");
  write_text(dir_.path() / "sessions/.new-2026-12-14T110000-x/white/N.png", "linked");
  fs::create_directories(dir_.path() / "sessions/.deleted-old");
  write_text(dir_.path() / "calibrations/.current-calibration.tmp-1-0", "x");
  write_text(dir_.path() / ".current-calibration.tmp-77-0", "half an id");
  reopen();
  EXPECT_THAT(store_->recovery().removed_temporary,
              UnorderedElementsAre(".current-calibration.tmp-77-0",
                                   "calibrations/.current-calibration.tmp-1-0",
                                   "sessions/.deleted-old", "sessions/.new-2026-12-14T110000-x"));
  std::vector<std::string> left;
  for (const auto& entry : fs::directory_iterator(dir_.path() / "sessions"))
    left.push_back(entry.path().filename().string());
  EXPECT_THAT(left, ElementsAre(id_));
  EXPECT_TRUE(store_->current_calibration().has_value());
}

}  // namespace
}  // namespace horizon::daemon
