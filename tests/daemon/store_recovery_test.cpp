// Start-up after a crash, power loss or kill -9: what recovery repairs, and
// that it touches nothing else.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "horizon/daemon/store/session_store.hpp"
#include "horizon/daemon/store/store_error.hpp"
#include "horizon/pipeline/io/sha256.hpp"
#include "store_fixtures.hpp"

namespace horizon::daemon {
namespace {

namespace fs = std::filesystem;
using namespace horizon::daemon::testing;
using nlohmann::json;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::IsEmpty;
using ::testing::Not;
using ::testing::SizeIs;

// A state directory as a crash leaves it: a complete session, an interrupted
// one, and one still `capturing` with its first four targets.
class StoreRecovery : public ::testing::Test {
 protected:
  void SetUp() override {
    store_ = SessionStore::open(dir_.path(), fakes_.options());
    make_calibration(*store_);
    complete_ = store_->create_session(session_request("done")).id;
    for (const auto& lamp : kLamps)
      store_->write_session_image(complete_, ImageSlot::target(lamp), frame(11));
    store_->write_session_image(complete_, ImageSlot::dark(), frame(12));
    store_->complete_session(complete_);
    cancelled_ = store_->create_session(session_request("cancelled")).id;
    store_->write_session_image(cancelled_, ImageSlot::target("N"), frame(13));
    store_->interrupt_session(cancelled_);
    capturing_ = store_->create_session(session_request("killed")).id;
    for (const auto& lamp : {"N", "NE", "E", "SE"})
      store_->write_session_image(capturing_, ImageSlot::target(lamp), frame(20));
    store_.reset();  // what kill -9 leaves on disk is exactly this: no destructor writes
  }

  void reopen() { store_ = SessionStore::open(dir_.path(), fakes_.options()); }
  fs::path folder(const std::string& id) const { return dir_.path() / "sessions" / id; }
  json manifest(const std::string& id) const { return read_json(folder(id) / "session.json"); }

  ScratchDir dir_;
  Fakes fakes_;
  std::unique_ptr<SessionStore> store_;
  std::string complete_, cancelled_, capturing_;
};

TEST_F(StoreRecovery, MarksTheCaptureInterruptedAndKeepsEverythingElseByteIdentical) {
  const auto before = file_hashes(dir_.path());
  json was = manifest(capturing_);
  reopen();
  EXPECT_THAT(store_->recovery().interrupted, ElementsAre("session " + capturing_));
  EXPECT_THAT(store_->recovery().recorded_images, IsEmpty());
  EXPECT_EQ(manifest(capturing_)["state"], "interrupted");
  EXPECT_EQ(store_->session(capturing_).missing.target,
            (std::vector<std::string>{"S", "SW", "W", "NW"}));
  auto after = file_hashes(dir_.path());
  const std::string changed = "sessions/" + capturing_ + "/session.json";
  EXPECT_NE(after.at(changed), before.at(changed));
  after.erase(changed);
  auto unchanged = before;
  unchanged.erase(changed);
  EXPECT_EQ(after, unchanged);
  // Apart from its state, the manifest says what it said.
  was["state"] = "interrupted";
  EXPECT_EQ(was, manifest(capturing_)) << "only the state may change";
}

TEST_F(StoreRecovery, RecordsAnImageThatReachedTheDiskButNotTheManifest) {
  // The crash fell between target/S.png's rename and session.json's update.
  cv::imwrite((folder(capturing_) / "target/S.png").string(), frame(21));
  const std::string sha = pipeline::sha256_file(folder(capturing_) / "target/S.png");
  const auto before = file_hashes(dir_.path());
  reopen();
  EXPECT_THAT(store_->recovery().recorded_images,
              ElementsAre("sessions/" + capturing_ + "/target/S.png"));
  const json entry = manifest(capturing_)["images"]["target"]["S"];
  EXPECT_EQ(entry["file"], "target/S.png");
  EXPECT_EQ(entry["sha256"], sha);
  EXPECT_EQ(manifest(capturing_)["state"], "interrupted");
  EXPECT_EQ(store_->missing_images(capturing_).target, (std::vector<std::string>{"SW", "W", "NW"}));
  auto after = file_hashes(dir_.path());
  for (const auto& [file, hash] : before) {
    if (file != "sessions/" + capturing_ + "/session.json") {
      EXPECT_EQ(after.at(file), hash) << file;
    }
  }
  EXPECT_THAT(after, SizeIs(before.size()));
}

TEST_F(StoreRecovery, MovesAnUnreadableImageAsideAndNeverDeletesIt) {
  const std::string half_a_png = read_text(folder(capturing_) / "target/N.png").substr(0, 40);
  write_text(folder(capturing_) / "target/S.png", half_a_png);
  reopen();
  ASSERT_THAT(store_->recovery().orphaned_images, SizeIs(1));
  EXPECT_THAT(store_->recovery().orphaned_images[0],
              HasSubstr("sessions/" + capturing_ + "/target/S.png -> S.png.orphan"));
  EXPECT_FALSE(fs::exists(folder(capturing_) / "target/S.png"));
  EXPECT_EQ(read_text(folder(capturing_) / "target/S.png.orphan"), half_a_png);
  EXPECT_FALSE(manifest(capturing_)["images"]["target"].contains("S"));
  EXPECT_THAT(store_->missing_images(capturing_).target, ElementsAre("S", "SW", "W", "NW"));
}

TEST_F(StoreRecovery, AnImageOfAnotherSizeIsMovedAsideToo) {
  cv::imwrite((folder(capturing_) / "target/S.png").string(), cv::Mat(5, 5, CV_16UC1, 7.0));
  write_text(folder(capturing_) / "target/S.png.orphan", "an older orphan");
  reopen();
  ASSERT_THAT(store_->recovery().orphaned_images, SizeIs(1));
  EXPECT_THAT(store_->recovery().orphaned_images[0],
              HasSubstr("S.png.orphan-2 (it is 5x5 px, the capture's frames are 16x12 px)"));
  EXPECT_EQ(read_text(folder(capturing_) / "target/S.png.orphan"), "an older orphan");
  EXPECT_TRUE(fs::exists(folder(capturing_) / "target/S.png.orphan-2"));
}

TEST_F(StoreRecovery, AFailedSessionsUnrecordedImageIsAdoptedOnResume) {
  reopen();
  store_->resume_session(capturing_);
  store_->fail_session(capturing_, {"disk_full", "session.json could not be written"});
  // The image was renamed into place; its manifest update was what failed.
  cv::imwrite((folder(capturing_) / "target/S.png").string(), frame(22));
  const SessionInfo resumed = store_->resume_session(capturing_);
  EXPECT_THAT(resumed.missing.target, ElementsAre("SW", "W", "NW"));
  EXPECT_EQ(manifest(capturing_)["images"]["target"]["S"]["sha256"],
            pipeline::sha256_file(folder(capturing_) / "target/S.png"));
}

TEST_F(StoreRecovery, AnUnreadableManifestIsReportedAndLeftAsItIs) {
  write_text(folder(cancelled_) / "session.json", "{\"format\": \"horizon-session/1\", trunc");
  const auto before = file_hashes(folder(cancelled_));
  reopen();
  ASSERT_THAT(store_->recovery().unreadable, SizeIs(1));
  EXPECT_THAT(store_->recovery().unreadable[0], HasSubstr("sessions/" + cancelled_ + ": "));
  EXPECT_EQ(file_hashes(folder(cancelled_)), before);
  // Listed last (it has no creation time to sort by) with the reason, not
  // hidden (issue 14, defect 8).
  std::vector<std::string> listed;
  for (const auto& session : store_->sessions())
    listed.push_back(session.id + " " + session.state);
  EXPECT_THAT(listed, ElementsAre(capturing_ + " interrupted", complete_ + " complete",
                                  cancelled_ + " unreadable"));
  const SessionInfo unreadable = store_->session(cancelled_);
  EXPECT_THAT(unreadable.problem,
              HasSubstr("sessions/" + cancelled_ + "/session.json cannot be read"));
  EXPECT_THAT(unreadable.problem, Not(HasSubstr(dir_.path().string())));
  EXPECT_EQ(store_->session(complete_).state, "complete");
  EXPECT_EQ(file_hashes(folder(cancelled_)), before);
}

// An imported session (horizon import) copied among the daemon's is not one
// the store can resume or re-capture: reported, and left as it is.
TEST_F(StoreRecovery, AVersion2SessionIsNotTheStores) {
  json imported = manifest(complete_);
  imported["format"] = "horizon-session/2";
  imported["white_reference"] = "images";
  write_text(folder(complete_) / "session.json", imported.dump(2));
  const auto before = file_hashes(folder(complete_));
  reopen();
  ASSERT_THAT(store_->recovery().unreadable, SizeIs(1));
  EXPECT_THAT(store_->recovery().unreadable[0],
              HasSubstr("is a horizon-session/2 session (an import); the daemon's store holds "
                        "only horizon-session/1 sessions it captured"));
  EXPECT_EQ(file_hashes(folder(complete_)), before);
}

TEST_F(StoreRecovery, AManifestWhoseIdIsNotItsFoldersNameIsUnreadable) {
  fs::rename(folder(cancelled_), folder("renamed"));
  reopen();
  ASSERT_THAT(store_->recovery().unreadable, SizeIs(1));
  EXPECT_THAT(
      store_->recovery().unreadable[0],
      HasSubstr("says its id is \"" + cancelled_ + "\", but its folder is named \"renamed\""));
  ASSERT_EQ(store_->sessions().size(), 3u);
  EXPECT_EQ(store_->session("renamed").state, kUnreadable);
  EXPECT_THAT(store_->session("renamed").problem, HasSubstr("rename one to match the other"));
}

TEST_F(StoreRecovery, ACalibrationBeingCapturedIsInterruptedWithItsImagesAdopted) {
  reopen();
  NewCalibration request;
  request.frame_size = kFrame;
  const std::string id = store_->create_calibration(request).id;
  store_->write_calibration_image(id, ImageSlot::white("N"), frame(31));
  const fs::path calibration = dir_.path() / "calibrations" / id;
  store_.reset();
  cv::imwrite((calibration / "white/NE.png").string(), frame(32));
  reopen();
  EXPECT_THAT(store_->recovery().interrupted, ElementsAre("calibration " + id));
  EXPECT_THAT(store_->recovery().recorded_images,
              ElementsAre("calibrations/" + id + "/white/NE.png"));
  const CalibrationInfo info = store_->calibration(id);
  EXPECT_EQ(info.state, "interrupted");
  EXPECT_THAT(info.missing.white, ElementsAre("E", "SE", "S", "SW", "W", "NW"));
  EXPECT_EQ(info.white.at("NE").sha256, pipeline::sha256_file(calibration / "white/NE.png"));
}

TEST_F(StoreRecovery, AReportSaysWhatWasDoneInWords) {
  reopen();
  ASSERT_THAT(store_->recovery().lines(), SizeIs(1));
  EXPECT_THAT(store_->recovery().lines()[0],
              HasSubstr("session " + capturing_ + " was being captured when horizond stopped"));
  store_.reset();
  reopen();
  EXPECT_TRUE(store_->recovery().empty()) << "a second start has nothing left to repair";
}

TEST_F(StoreRecovery, OnlyOneStoreAtATimeUsesAStateDirectory) {
  reopen();
  try {
    SessionStore::open(dir_.path(), fakes_.options());
    FAIL() << "two stores opened one state directory";
  } catch (const StoreError& error) {
    EXPECT_EQ(error.code(), StoreErrorCode::StateDirBusy);
    EXPECT_THAT(error.what(), HasSubstr("another horizond is using the state directory"));
  }
  EXPECT_EQ(manifest(capturing_)["state"], "interrupted");
  store_.reset();
  EXPECT_NO_THROW(reopen());
}

}  // namespace
}  // namespace horizon::daemon
