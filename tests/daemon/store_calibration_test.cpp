// Calibration sets: created, filled image by image, checked, made current, aged.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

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

class StoreCalibration : public ::testing::Test {
 protected:
  void SetUp() override { store_ = SessionStore::open(dir_.path(), fakes_.options()); }

  CalibrationInfo create() {
    NewCalibration request;
    request.frame_size = kFrame;
    request.details = {{"board", {{"inner_corners", {9, 6}}, {"square_mm", 5.0}}}};
    return store_->create_calibration(request);
  }
  json manifest(const std::string& id) const {
    return read_json(dir_.path() / "calibrations" / id / "calibration.json");
  }

  ScratchDir dir_;
  Fakes fakes_;
  std::unique_ptr<SessionStore> store_;
};

TEST_F(StoreCalibration, StartsEmptyAndCapturing) {
  const CalibrationInfo info = create();
  EXPECT_EQ(info.id, "2026-12-14T103107");
  EXPECT_EQ(info.state, "capturing");
  EXPECT_EQ(info.created, "2026-12-14T10:31:07Z");
  EXPECT_EQ(info.frame_size, kFrame);
  EXPECT_FALSE(info.current);
  EXPECT_THAT(info.missing.white, ElementsAre("N", "NE", "E", "SE", "S", "SW", "W", "NW"));
  EXPECT_TRUE(info.missing.dark);
  EXPECT_TRUE(info.missing.checkerboard);
  EXPECT_EQ(info.details["board"]["square_mm"], 5.0);
  const json document = manifest(info.id);
  EXPECT_EQ(document["format"], "horizon-calibration/1");
  EXPECT_EQ(document["plan"]["width"], 16);
}

TEST_F(StoreCalibration, RecordsEachImageAndCompletesWithItsChecks) {
  const std::string id = create().id;
  store_->write_calibration_image(id, ImageSlot::white("N"), frame(1), {{"captured_at", "x"}});
  EXPECT_EQ(manifest(id)["images"]["white"]["N"]["sha256"],
            pipeline::sha256_file(dir_.path() / "calibrations" / id / "white/N.png"));
  EXPECT_EQ(manifest(id)["images"]["white"]["N"]["captured_at"], "x");
  EXPECT_THAT(error_message([&] { store_->complete_calibration(id, {}); }),
              HasSubstr("lacks white references of lamps NE, E, SE, S, SW, W and NW"));
  EXPECT_THAT(error_message([&] { store_->set_current_calibration(id); }),
              HasSubstr("it is capturing, not complete"));
  for (const auto& lamp : {"NE", "E", "SE", "S", "SW", "W", "NW"})
    store_->write_calibration_image(id, ImageSlot::white(lamp), frame(2));
  store_->write_calibration_image(id, ImageSlot::dark(), frame(3));
  store_->write_calibration_image(id, ImageSlot::checkerboard(), frame(4));
  const json checks{{"board_found", true}, {"residual_px", 0.21}};
  const CalibrationInfo done = store_->complete_calibration(id, checks);
  EXPECT_EQ(done.state, "complete");
  EXPECT_EQ(done.checks, checks);
  EXPECT_TRUE(done.missing.empty());
  EXPECT_EQ(manifest(id)["checks"], checks);
}

TEST_F(StoreCalibration, RefusesTargetImagesAndOverwrites) {
  const std::string id = create().id;
  EXPECT_THAT(
      error_message([&] { store_->write_calibration_image(id, ImageSlot::target("N"), frame(1)); }),
      HasSubstr("not part of its plan"));
  store_->write_calibration_image(id, ImageSlot::dark(), frame(1));
  EXPECT_THAT(
      error_message([&] { store_->write_calibration_image(id, ImageSlot::dark(), frame(9)); }),
      HasSubstr("is already stored"));
}

TEST_F(StoreCalibration, TheCurrentSetIsTheOneNewSessionsUseAndHasAnAge) {
  EXPECT_FALSE(store_->current_calibration());
  const CalibrationInfo first = make_calibration(*store_);
  fakes_.now += std::chrono::hours(1);
  const CalibrationInfo second = make_calibration(*store_);
  ASSERT_TRUE(store_->current_calibration());
  EXPECT_EQ(store_->current_calibration()->id, second.id);
  std::vector<std::string> ids;
  std::vector<bool> current;
  for (const auto& info : store_->calibrations()) {
    ids.push_back(info.id);
    current.push_back(info.current);
  }
  EXPECT_THAT(ids, ElementsAre(second.id, first.id));
  EXPECT_THAT(current, ElementsAre(true, false));
  EXPECT_EQ(read_text(dir_.path() / "current-calibration"), second.id + "\n");
  EXPECT_EQ(first.age(fakes_.now + std::chrono::minutes(30)), std::chrono::minutes(90));

  store_->set_current_calibration(first.id);
  EXPECT_EQ(store_->create_session(session_request()).calibration_id, first.id);
}

TEST_F(StoreCalibration, AFailedSetKeepsItsFailureAndChecks) {
  const std::string id = create().id;
  const CalibrationInfo failed = store_->fail_calibration(
      id, {"board_not_found", "no checkerboard found in the image"}, {{"board_found", false}});
  EXPECT_EQ(failed.state, "failed");
  ASSERT_TRUE(failed.failure);
  EXPECT_EQ(failed.failure->code, "board_not_found");
  EXPECT_EQ(failed.checks["board_found"], false);
  EXPECT_EQ(manifest(id)["failure"]["message"], "no checkerboard found in the image");
}

TEST_F(StoreCalibration, UnknownKeysSurviveARewrite) {
  const std::string id = create().id;
  json document = manifest(id);
  document["lab"] = {{"room", "B12"}};
  write_json(dir_.path() / "calibrations" / id / "calibration.json", document);
  store_->write_calibration_image(id, ImageSlot::white("N"), frame(1));
  EXPECT_EQ(manifest(id)["lab"]["room"], "B12");
}

TEST_F(StoreCalibration, AnEntryPointingOutsideItsFolderMakesTheSetUnreadable) {
  const std::string id = create().id;
  json document = manifest(id);
  document["images"]["white"]["N"] = {{"file", "../../etc/passwd"},
                                      {"sha256", std::string(64, 'a')}};
  write_json(dir_.path() / "calibrations" / id / "calibration.json", document);
  // Listed, with the reason, rather than hidden (issue 14, defect 8).
  const CalibrationInfo info = store_->calibration(id);
  EXPECT_EQ(info.state, kUnreadable);
  EXPECT_THAT(info.problem, HasSubstr("calibrations/" + id + "/calibration.json cannot be read"));
  EXPECT_THAT(info.problem, HasSubstr("\"file\" must be \"white/N.png\""));
  EXPECT_THAT(info.problem, Not(HasSubstr(dir_.path().string())));
  ASSERT_EQ(store_->calibrations().size(), 1u);
  EXPECT_EQ(store_->calibrations()[0].state, kUnreadable);
  store_.reset();
  store_ = SessionStore::open(dir_.path(), fakes_.options());
  ASSERT_EQ(store_->recovery().unreadable.size(), 1u);
  EXPECT_THAT(store_->recovery().unreadable[0], HasSubstr("calibrations/" + id));
}

}  // namespace
}  // namespace horizon::daemon
