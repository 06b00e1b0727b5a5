// grab_settled: stale frames dropped by timestamp, extra frames discarded, K averaged.

#include "horizon/drivers/frame_grabber.hpp"

#include <gtest/gtest.h>

#include <deque>

#include "horizon/drivers/hardware_fault.hpp"

namespace horizon::drivers {
namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

// A camera that delivers a scripted list of frames: (start of exposure, grey level).
class ScriptedCamera final : public Camera {
 public:
  void push(Clock::time_point stamp, std::uint16_t level, int saturated = 0) {
    Frame frame;
    frame.image = cv::Mat(2, 3, CV_16UC1, cv::Scalar(level));
    frame.metadata.timestamp = stamp;
    frame.metadata.saturated_pixels = saturated;
    frame.metadata.sequence = next_sequence_++;
    frames_.push_back(frame);
  }
  void open() override {}
  void configure(const CameraSettings& /*settings*/) override {}
  CameraSettings settings() const override { return {}; }
  Frame capture(std::chrono::milliseconds timeout) override {
    timeouts.push_back(timeout);
    if (frames_.empty()) {
      throw HardwareFault(FaultCode::FrameTimeout, "no frame");
    }
    Frame frame = frames_.front();
    frames_.pop_front();
    return frame;
  }
  std::string describe() const override { return "scripted camera"; }

  std::vector<std::chrono::milliseconds> timeouts;
  std::size_t left() const { return frames_.size(); }

 private:
  std::deque<Frame> frames_;
  std::uint64_t next_sequence_ = 0;
};

TEST(GrabSettled, DropsFramesExposedBeforeTheLampSettled) {
  const Clock::time_point settled = Clock::now();
  ScriptedCamera camera;
  camera.push(settled - 40ms, 100);  // old lamp state
  camera.push(settled - 1us, 200);   // began a hair too early
  camera.push(settled, 300);         // the first good one
  camera.push(settled + 30ms, 400);
  GrabRequest request;
  request.not_before = settled;
  request.frame_timeout = 250ms;
  const GrabbedImage image = grab_settled(camera, request);
  EXPECT_EQ(image.frames_dropped, 2);
  EXPECT_EQ(image.frames_averaged, 1);
  EXPECT_EQ(image.frame.image.at<std::uint16_t>(0, 0), 300);
  EXPECT_EQ(image.frame.metadata.timestamp, settled);
  EXPECT_EQ(camera.left(), 1U);
  for (const auto timeout : camera.timeouts) {
    EXPECT_EQ(timeout, 250ms) << "every frame gets the per-frame timeout";
  }
}

TEST(GrabSettled, DiscardsExtraFramesThenAveragesWithRounding) {
  const Clock::time_point settled = Clock::now();
  ScriptedCamera camera;
  camera.push(settled + 1ms, 9000);  // fresh, but the config says discard one more
  camera.push(settled + 2ms, 1000, 0);
  camera.push(settled + 3ms, 1001, 5);
  camera.push(settled + 4ms, 1001, 2);
  camera.push(settled + 5ms, 1001, 0);
  GrabRequest request;
  request.not_before = settled;
  request.extra_frames_to_discard = 1;
  request.frames_to_average = 4;
  const GrabbedImage image = grab_settled(camera, request);
  EXPECT_EQ(image.frames_dropped, 1);
  EXPECT_EQ(image.frames_averaged, 4);
  // (1000 + 3 * 1001) / 4 = 1000.75 -> 1001
  EXPECT_EQ(image.frame.image.at<std::uint16_t>(1, 2), 1001);
  EXPECT_EQ(image.frame.image.type(), CV_16UC1);
  EXPECT_EQ(image.frame.metadata.timestamp, settled + 2ms) << "the first averaged frame's";
  EXPECT_EQ(image.frame.metadata.saturated_pixels, 5) << "the worst of the averaged frames";
  EXPECT_EQ(image.frame.metadata.sequence, 4U) << "the last averaged frame's";
  EXPECT_EQ(camera.left(), 0U);
}

TEST(GrabSettled, ACameraThatOnlySendsOldFramesIsATimeout) {
  const Clock::time_point settled = Clock::now();
  ScriptedCamera camera;
  for (int i = 0; i < 10; ++i) {
    camera.push(settled - 1s, 100);
  }
  GrabRequest request;
  request.not_before = settled;
  request.max_stale_frames = 4;
  try {
    grab_settled(camera, request);
    FAIL() << "expected a fault";
  } catch (const HardwareFault& fault) {
    EXPECT_EQ(fault.code(), FaultCode::FrameTimeout);
    EXPECT_NE(std::string(fault.what()).find("before the lamp settled"), std::string::npos);
  }
  EXPECT_EQ(camera.left(), 5U) << "gives up after max_stale_frames + 1 stale frames";
}

TEST(GrabSettled, PassesTheCamerasTimeoutThrough) {
  ScriptedCamera camera;
  EXPECT_THROW(grab_settled(camera, {}), HardwareFault);
}

}  // namespace
}  // namespace horizon::drivers
