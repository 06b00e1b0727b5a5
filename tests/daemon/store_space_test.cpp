// The free-space check before a capture starts, through the store's seam.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "horizon/daemon/store/disk_space.hpp"
#include "horizon/daemon/store/session_store.hpp"
#include "horizon/daemon/store/store_error.hpp"
#include "store_fixtures.hpp"

namespace horizon::daemon {
namespace {

namespace fs = std::filesystem;
using namespace horizon::daemon::testing;
using ::testing::IsEmpty;

TEST(StoreSpace, EstimatesFramesAndMapsAtTwoBytesAPixelPlusTheMargin) {
  const SpaceMargin margin{0.10, 16'000'000};
  // 34 planes of 1000x1000 at 2 bytes: 68 MB, +10 %: 74.8 MB, +16 MB.
  EXPECT_EQ(estimate_bytes({1000, 1000}, 19, 15, margin), 90'800'000u);
  EXPECT_EQ(estimate_bytes({1000, 1000}, 0, 0, {0.0, 0}), 0u);
  EXPECT_EQ(megabytes_text(90'800'000), "91 MB");
  EXPECT_EQ(megabytes_text(1'000'000), "1 MB");
}

TEST(StoreSpace, TheSessionEstimateCountsItsImagesTheCalibrationsAndTheMaps) {
  ScratchDir dir;
  Fakes fakes;
  auto store = SessionStore::open(dir.path(), fakes.options());
  // 8 targets, a dark frame, 10 calibration images that may need copying, 15 map planes.
  EXPECT_EQ(store->estimate_session_bytes({1600, 1200}),
            estimate_bytes({1600, 1200}, 19, kMapPlanes, SpaceMargin{}));
  EXPECT_EQ(kMapPlanes, 15);
}

class StoreSpaceCheck : public ::testing::Test {
 protected:
  void SetUp() override {
    store_ = SessionStore::open(dir_.path(), fakes_.options());
    make_calibration(*store_);
  }

  ScratchDir dir_;
  Fakes fakes_;
  std::unique_ptr<SessionStore> store_;
};

TEST_F(StoreSpaceCheck, RefusesASessionThatWouldNotFitWithTheNumbers) {
  fakes_.space->set(12'400'000);
  const std::uintmax_t needed = store_->estimate_session_bytes(kFrame);
  try {
    store_->create_session(session_request());
    FAIL() << "a session was started on a full disk";
  } catch (const StoreError& error) {
    EXPECT_EQ(error.code(), StoreErrorCode::DiskFull);
    EXPECT_EQ(std::string(error.what()),
              "a session needs " + megabytes_text(needed) +
                  ", 12 MB free on the state directory's disk; free some space (delete old "
                  "sessions) and try again");
  }
  EXPECT_EQ(fakes_.space->asked(), dir_.path());
  EXPECT_THAT(store_->sessions(), IsEmpty());
  EXPECT_TRUE(fs::is_empty(dir_.path() / "sessions"));
}

TEST_F(StoreSpaceCheck, StartsWhenExactlyTheEstimateIsFree) {
  fakes_.space->set(store_->estimate_session_bytes(kFrame));
  EXPECT_EQ(store_->create_session(session_request()).state, "capturing");
}

TEST_F(StoreSpaceCheck, RefusesACalibrationThatWouldNotFit) {
  fakes_.space->set(1'000'000);
  NewCalibration request;
  request.frame_size = {4000, 3000};  // 10 frames of 24 MB
  try {
    store_->create_calibration(request);
    FAIL() << "a calibration was started on a full disk";
  } catch (const StoreError& error) {
    EXPECT_EQ(error.code(), StoreErrorCode::DiskFull);
    EXPECT_THAT(error.what(), ::testing::StartsWith("a calibration needs 280 MB, 1 MB free on "));
  }
  EXPECT_EQ(store_->calibrations().size(), 1u);
}

}  // namespace
}  // namespace horizon::daemon
