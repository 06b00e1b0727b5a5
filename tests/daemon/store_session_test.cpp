// Sessions: creation with the calibration linked in, one image at a time,
// never overwriting, the missing list for resume, state changes, deletion.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <thread>

#include "horizon/daemon/store/session_store.hpp"
#include "horizon/daemon/store/store_error.hpp"
#include "horizon/pipeline/io/directions.hpp"
#include "horizon/pipeline/io/sha256.hpp"
#include "store_fixtures.hpp"

namespace horizon::daemon {
namespace {

namespace fs = std::filesystem;
using namespace horizon::daemon::testing;
using nlohmann::json;
using ::testing::ElementsAre;
using ::testing::ElementsAreArray;
using ::testing::HasSubstr;
using ::testing::IsEmpty;
using ::testing::Not;

StoreErrorCode code_of(const std::function<void()>& action) {
  try {
    action();
  } catch (const StoreError& error) {
    return error.code();
  }
  ADD_FAILURE() << "no StoreError was thrown";
  return StoreErrorCode::Io;
}

ino_t inode(const fs::path& file) {
  struct stat status {};
  EXPECT_EQ(::stat(file.c_str(), &status), 0) << file;
  return status.st_ino;
}

class StoreSession : public ::testing::Test {
 protected:
  void SetUp() override {
    store_ = SessionStore::open(dir_.path(), fakes_.options());
    calibration_ = make_calibration(*store_);
  }

  std::string create(const NewSession& request = session_request()) {
    return store_->create_session(request).id;
  }
  fs::path folder(const std::string& id) const { return dir_.path() / "sessions" / id; }
  json manifest(const std::string& id) const { return read_json(folder(id) / "session.json"); }

  ScratchDir dir_;
  Fakes fakes_;
  std::unique_ptr<SessionStore> store_;
  CalibrationInfo calibration_;
};

TEST_F(StoreSession, CreatesASelfContainedFolderWithTheCalibrationHardLinked) {
  const SessionInfo session = store_->create_session(session_request());
  EXPECT_EQ(session.id, "2026-12-14T103107-small-objects");
  EXPECT_EQ(session.state, "capturing");
  EXPECT_EQ(session.calibration_id, calibration_.id);
  EXPECT_EQ(session.folder, folder(session.id));
  const json document = manifest(session.id);
  EXPECT_EQ(document["state"], "capturing");
  EXPECT_EQ(document["created"], "2026-12-14T10:31:07Z");
  EXPECT_EQ(document["calibration"]["linked_by"], "hard-link");
  EXPECT_EQ(document["images"]["target"], json::object());
  EXPECT_FALSE(document["images"].contains("dark"));
  for (const auto& lamp : kLamps) {
    const fs::path linked = folder(session.id) / "white" / (lamp + ".png");
    EXPECT_EQ(document["images"]["white"][lamp]["file"], "white/" + lamp + ".png");
    EXPECT_EQ(document["images"]["white"][lamp]["sha256"], calibration_.white.at(lamp).sha256);
    EXPECT_EQ(inode(linked), inode(calibration_.folder / "white" / (lamp + ".png"))) << lamp;
  }
  EXPECT_EQ(inode(folder(session.id) / "checkerboard.png"),
            inode(calibration_.folder / "checkerboard.png"));
  EXPECT_EQ(document["geometry"]["checkerboard"]["sha256"], calibration_.checkerboard->sha256);
  EXPECT_EQ(document["calibration"]["dark"]["file"], "calibration/dark.png");
  EXPECT_EQ(inode(folder(session.id) / "calibration/dark.png"),
            inode(calibration_.folder / "dark.png"));
  EXPECT_EQ(fakes_.links->calls, 10);
}

TEST_F(StoreSession, CopiesTheCalibrationWhenHardLinksFail) {
  fakes_.links->fail_with = std::make_error_code(std::errc::cross_device_link);
  const std::string id = create();
  EXPECT_EQ(manifest(id)["calibration"]["linked_by"], "copy");
  for (const auto& lamp : kLamps) {
    const fs::path copy = folder(id) / "white" / (lamp + ".png");
    const fs::path original = calibration_.folder / "white" / (lamp + ".png");
    EXPECT_NE(inode(copy), inode(original)) << lamp;
    EXPECT_EQ(read_text(copy), read_text(original)) << lamp;
  }
  EXPECT_EQ(read_text(folder(id) / "checkerboard.png"),
            read_text(calibration_.folder / "checkerboard.png"));
}

TEST_F(StoreSession, OtherLinkErrorsFailTheCreationAndLeaveNoFolder) {
  fakes_.links->fail_with = std::make_error_code(std::errc::permission_denied);
  EXPECT_THAT(error_message([&] { create(); }), HasSubstr("cannot link"));
  EXPECT_THAT(store_->sessions(), IsEmpty());
  EXPECT_TRUE(fs::is_empty(dir_.path() / "sessions"));
}

TEST_F(StoreSession, ADamagedCalibrationImageIsRefusedNotLinked) {
  // Replaced under its name, as a careless edit would: the manifest no longer matches.
  const fs::path white = calibration_.folder / "white/E.png";
  fs::remove(white);
  write_text(white, "not the image");
  EXPECT_EQ(store_->calibration(calibration_.id).state, kDamaged);
  EXPECT_THAT(error_message([&] { create(); }), HasSubstr("is damaged (white/E.png is 13 bytes, "));
  EXPECT_TRUE(fs::is_empty(dir_.path() / "sessions"));
}

TEST_F(StoreSession, AnImageChangedAtItsOwnSizeIsFoundWhenLinked) {
  // The listing only compares sizes; the link reads the bytes and their sha256.
  const fs::path white = calibration_.folder / "white/E.png";
  std::string bytes = read_text(white);
  bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 0x40);
  fs::remove(white);
  write_text(white, bytes);
  EXPECT_EQ(store_->calibration(calibration_.id).state, kComplete);
  try {
    create();
    ADD_FAILURE() << "a session was linked to a changed image";
  } catch (const StoreError& error) {
    EXPECT_EQ(error.code(), StoreErrorCode::Damaged);
    EXPECT_THAT(error.what(), HasSubstr("the calibration set is damaged"));
    EXPECT_THAT(error.what(), Not(HasSubstr(dir_.path().string())));
  }
  EXPECT_TRUE(fs::is_empty(dir_.path() / "sessions"));
}

TEST_F(StoreSession, SessionJsonListsExactlyTheImagesWrittenWithTheirSha256) {
  const std::string id = create();
  std::vector<std::string> written;
  int offset = 1000;
  for (const auto& lamp : kLamps) {
    const pipeline::ImageRef ref =
        store_->write_session_image(id, ImageSlot::target(lamp), frame(offset += 500));
    written.push_back(lamp);
    const json targets = manifest(id)["images"]["target"];
    std::vector<std::string> listed;
    for (const auto& [name, entry] : targets.items()) {
      listed.push_back(name);
      EXPECT_EQ(entry["sha256"],
                pipeline::sha256_file(folder(id) / entry["file"].get<std::string>()))
          << name;
    }
    std::sort(listed.begin(), listed.end());
    std::vector<std::string> expected = written;
    std::sort(expected.begin(), expected.end());
    EXPECT_EQ(listed, expected) << "after " << lamp;
    EXPECT_EQ(ref.file, "target/" + lamp + ".png");
    EXPECT_EQ(targets[lamp]["sha256"], ref.sha256);
    EXPECT_EQ(manifest(id)["state"], "capturing");
  }
  store_->write_session_image(id, ImageSlot::dark(), frame(50), {{"captured_at", "10:40"}});
  EXPECT_EQ(manifest(id)["images"]["dark"]["sha256"],
            pipeline::sha256_file(folder(id) / "dark.png"));
  EXPECT_EQ(manifest(id)["images"]["dark"]["captured_at"], "10:40");
  EXPECT_EQ(store_->complete_session(id).state, "complete");
  EXPECT_EQ(manifest(id)["state"], "complete");
}

TEST_F(StoreSession, TheFinishedFolderReadsBackWithThePipelineAnywhere) {
  const std::string id = create();
  for (const auto& lamp : kLamps)
    store_->write_session_image(id, ImageSlot::target(lamp), frame(lamp.size() * 700));
  store_->write_session_image(id, ImageSlot::dark(), frame(50));
  store_->complete_session(id);
  // Moved away from the state directory: nothing in it may point back there.
  ScratchDir elsewhere;
  fs::copy(folder(id), elsewhere.path() / "copy", fs::copy_options::recursive);
  store_.reset();
  fs::remove_all(dir_.path());
  const pipeline::Session session = pipeline::read_session(elsewhere.path() / "copy");
  EXPECT_EQ(session.manifest.id, id);
  EXPECT_EQ(session.images.white.size(), 8u);
  EXPECT_EQ(session.images.target.size(), 8u);
  EXPECT_EQ(session.images.dark.size(), kFrame);
  EXPECT_EQ(session.images.checkerboard.size(), kFrame);
  EXPECT_EQ(cv::norm(session.images.target.at("E"), frame(700), cv::NORM_INF), 0);
}

TEST_F(StoreSession, ADifferentImageIsNeverWrittenOverAStoredOne) {
  const std::string id = create();
  store_->write_session_image(id, ImageSlot::target("N"), frame(1000));
  const auto before = file_hashes(folder(id));
  const std::string message =
      error_message([&] { store_->write_session_image(id, ImageSlot::target("N"), frame(2000)); });
  EXPECT_THAT(message, HasSubstr("target/N.png of session " + id + " is already stored"));
  EXPECT_EQ(code_of([&] { store_->write_session_image(id, ImageSlot::target("N"), frame(2000)); }),
            StoreErrorCode::ImageExists);
  EXPECT_EQ(file_hashes(folder(id)), before);
}

TEST_F(StoreSession, TheSameImageAgainIsAnIdempotentRetry) {
  const std::string id = create();
  const auto first = store_->write_session_image(id, ImageSlot::target("N"), frame(1000));
  const std::string text = read_text(folder(id) / "session.json");
  const auto again = store_->write_session_image(id, ImageSlot::target("N"), frame(1000));
  EXPECT_EQ(again, first);
  EXPECT_EQ(read_text(folder(id) / "session.json"), text);
}

TEST_F(StoreSession, AnUnrecordedFileWithOtherBytesIsKeptAndTheImageRefused) {
  const std::string id = create();
  fs::create_directories(folder(id) / "target");
  write_text(folder(id) / "target/S.png", "someone else's file");
  EXPECT_EQ(code_of([&] { store_->write_session_image(id, ImageSlot::target("S"), frame(1)); }),
            StoreErrorCode::ImageExists);
  EXPECT_EQ(read_text(folder(id) / "target/S.png"), "someone else's file");
}

TEST_F(StoreSession, RefusesImagesThatDoNotFitThePlan) {
  const std::string id = create();
  EXPECT_EQ(code_of([&] {
              store_->write_session_image(id, ImageSlot::target("N"),
                                          cv::Mat(kFrame + kFrame, CV_16UC1, 0.0));
            }),
            StoreErrorCode::ImageRejected);
  EXPECT_EQ(code_of([&] {
              store_->write_session_image(id, ImageSlot::target("N"), cv::Mat(kFrame, CV_32FC1));
            }),
            StoreErrorCode::ImageRejected);
  EXPECT_EQ(code_of([&] { store_->write_session_image(id, ImageSlot::target("X"), frame(1)); }),
            StoreErrorCode::ImageRejected);
  EXPECT_EQ(code_of([&] { store_->write_session_image("../x", ImageSlot::target("N"), frame(1)); }),
            StoreErrorCode::InvalidId);
  EXPECT_EQ(code_of([&] { store_->write_session_image("nope", ImageSlot::target("N"), frame(1)); }),
            StoreErrorCode::NotFound);
  EXPECT_THAT(manifest(id)["images"]["target"], json::object());
}

TEST_F(StoreSession, ResumeCapturesOnlyTheMissingLampsAndKeepsTheRest) {
  const std::string id = create();
  for (const auto& lamp : {"N", "NE", "E", "SE"})
    store_->write_session_image(id, ImageSlot::target(lamp), frame(std::string(lamp).size() * 90));
  const auto first_four = file_hashes(folder(id) / "target");
  EXPECT_EQ(store_->interrupt_session(id).state, "interrupted");
  // Half a capture is still a sound folder that the pipeline's tools can read.
  const pipeline::Session half =
      pipeline::read_session(folder(id), pipeline::ReadSessionOptions{.allow_incomplete = true});
  EXPECT_EQ(half.images.target.size(), 4u);
  EXPECT_EQ(half.manifest.state, "interrupted");
  EXPECT_EQ(code_of([&] { store_->write_session_image(id, ImageSlot::target("S"), frame(1)); }),
            StoreErrorCode::WrongState);

  const SessionInfo resumed = store_->resume_session(id);
  EXPECT_EQ(resumed.state, "capturing");
  EXPECT_THAT(resumed.missing.target, ElementsAre("S", "SW", "W", "NW"));
  EXPECT_TRUE(resumed.missing.dark);
  EXPECT_THAT(resumed.missing.white, IsEmpty());
  EXPECT_FALSE(resumed.missing.checkerboard);
  EXPECT_EQ(store_->missing_images(id), resumed.missing);
  EXPECT_THAT(resumed.missing.slots(),
              ElementsAre(ImageSlot::dark(), ImageSlot::target("S"), ImageSlot::target("SW"),
                          ImageSlot::target("W"), ImageSlot::target("NW")));
  EXPECT_EQ(resumed.missing.description(),
            "target images of lamps S, SW, W and NW and the dark frame");

  for (const ImageSlot& slot : resumed.missing.slots())
    store_->write_session_image(id, slot, frame(7));
  EXPECT_TRUE(store_->missing_images(id).empty());
  EXPECT_EQ(store_->complete_session(id).state, "complete");
  auto after = file_hashes(folder(id) / "target");
  for (const auto& [file, sha] : first_four)
    EXPECT_EQ(after.at(file), sha) << file;
}

TEST_F(StoreSession, CompletingASessionThatLacksImagesIsRefused) {
  const std::string id = create();
  store_->write_session_image(id, ImageSlot::target("N"), frame(1));
  const std::string message = error_message([&] { store_->complete_session(id); });
  EXPECT_THAT(message, HasSubstr("lacks target images of lamps NE, E, SE, S, SW, W and NW and "
                                 "the dark frame"));
  EXPECT_EQ(manifest(id)["state"], "capturing");
}

TEST_F(StoreSession, WithoutItsOwnDarkFrameTheCalibrationsIsUsed) {
  NewSession request = session_request();
  request.capture_dark = false;
  const std::string id = create(request);
  EXPECT_EQ(manifest(id)["images"]["dark"]["file"], "calibration/dark.png");
  EXPECT_EQ(manifest(id)["images"]["dark"]["sha256"], calibration_.dark->sha256);
  EXPECT_FALSE(store_->missing_images(id).dark);
}

TEST_F(StoreSession, AFailureIsRecordedWithItsCodeAndMessage) {
  const std::string id = create();
  const SessionInfo failed =
      store_->fail_session(id, {"lamp_not_lighting", "lamp SW did not light the target"});
  EXPECT_EQ(failed.state, "failed");
  ASSERT_TRUE(failed.failure);
  EXPECT_EQ(failed.failure->code, "lamp_not_lighting");
  EXPECT_EQ(manifest(id)["failure"],
            (json{{"code", "lamp_not_lighting"}, {"message", "lamp SW did not light the target"}}));
  // After a new bulb, a failed session resumes; the failure is then history.
  EXPECT_EQ(store_->resume_session(id).state, "capturing");
  EXPECT_FALSE(manifest(id).contains("failure"));
}

TEST_F(StoreSession, UnknownKeysAreKeptWhenSessionJsonIsRewritten) {
  const std::string id = create();
  json document = manifest(id);
  document["operator"] = "ada";
  document["camera"]["model"] = "sim";
  write_json(folder(id) / "session.json", document);
  store_->write_session_image(id, ImageSlot::target("W"), frame(3), {{"lamp_on_ms", 412}});
  const json rewritten = manifest(id);
  EXPECT_EQ(rewritten["operator"], "ada");
  EXPECT_EQ(rewritten["camera"]["model"], "sim");
  EXPECT_EQ(rewritten["images"]["target"]["W"]["lamp_on_ms"], 412);
  EXPECT_EQ(rewritten["plan"], (json{{"dark", true}, {"width", 16}, {"height", 12}}));
}

TEST_F(StoreSession, ASessionBeingCapturedCannotBeDeleted) {
  const std::string id = create();
  EXPECT_THAT(error_message([&] { store_->delete_session(id); }),
              HasSubstr("while it is being captured"));
  EXPECT_TRUE(fs::exists(folder(id) / "session.json"));
  store_->interrupt_session(id);
  store_->delete_session(id);
  EXPECT_FALSE(fs::exists(folder(id)));
  EXPECT_TRUE(fs::is_empty(dir_.path() / "sessions"));
  // The calibration's images, hard-linked into it, are still whole.
  EXPECT_EQ(pipeline::sha256_file(calibration_.folder / "white/N.png"),
            calibration_.white.at("N").sha256);
  EXPECT_EQ(code_of([&] { store_->delete_session(id); }), StoreErrorCode::NotFound);
  EXPECT_EQ(code_of([&] { store_->delete_session("../calibrations"); }), StoreErrorCode::InvalidId);
}

TEST_F(StoreSession, ListsSessionsNewestFirstWithUniqueIds) {
  const std::string first = create();
  const std::string same_second = create();
  fakes_.now += std::chrono::minutes(5);
  const std::string later = create(session_request("coins"));
  EXPECT_EQ(same_second, first + "-2");
  EXPECT_EQ(later, "2026-12-14T103607-coins");
  std::vector<std::string> ids;
  for (const auto& session : store_->sessions())
    ids.push_back(session.id);
  EXPECT_THAT(ids, ElementsAre(later, same_second, first));
  EXPECT_EQ(store_->session(later).missing.target.size(), 8u);
  EXPECT_EQ(store_->session_manifest(later).id, later);
  EXPECT_EQ(store_->maps_folder(later), folder(later) / "maps");
}

TEST_F(StoreSession, NeedsACompleteCalibrationOfTheSameFrameSize) {
  NewSession request = session_request();
  request.frame_size = kFrame + kFrame;
  EXPECT_THAT(error_message([&] { create(request); }),
              HasSubstr("was taken at 16x12 px, but the camera now gives 32x24 px"));
  request = session_request();
  request.calibration_id = "2020-01-01T000000";
  EXPECT_EQ(code_of([&] { create(request); }), StoreErrorCode::NotFound);
  request.calibration_id = "../sessions";
  EXPECT_EQ(code_of([&] { create(request); }), StoreErrorCode::InvalidId);
}

TEST_F(StoreSession, ImagesWrittenFromSeveralThreadsAreAllRecorded) {
  const std::string id = create();
  std::vector<std::thread> writers;
  for (std::size_t i = 0; i < kLamps.size(); ++i) {
    writers.emplace_back([&, i] {
      store_->write_session_image(id, ImageSlot::target(kLamps[i]), frame(static_cast<int>(i)));
    });
  }
  std::thread lister([&] {
    for (int n = 0; n < 20; ++n)
      EXPECT_EQ(store_->sessions().size(), 1u);
  });
  for (auto& writer : writers)
    writer.join();
  lister.join();
  EXPECT_EQ(manifest(id)["images"]["target"].size(), 8u);
  for (const auto& lamp : kLamps)
    EXPECT_EQ(manifest(id)["images"]["target"][lamp]["sha256"],
              pipeline::sha256_file(folder(id) / "target" / (lamp + ".png")));
}

TEST(StoreSessionWithoutCalibration, IsRefusedWithAClearMessage) {
  ScratchDir dir;
  Fakes fakes;
  auto store = SessionStore::open(dir.path(), fakes.options());
  try {
    store->create_session(session_request());
    FAIL() << "created a session without a calibration";
  } catch (const StoreError& error) {
    EXPECT_EQ(error.code(), StoreErrorCode::NoCalibration);
    EXPECT_THAT(error.what(), HasSubstr("calibrate the rig first"));
  }
}

}  // namespace
}  // namespace horizon::daemon
