// Capturing from the fake V4L2 device: pixels, timestamps, timeouts and the
// faults of a real camera (corrupt buffers, short frames, unplugging), and the
// settled-frame grabber on top.

#include <gtest/gtest.h>

#include "fakes/fake_v4l2_device.hpp"
#include "horizon/drivers/frame_grabber.hpp"
#include "horizon/drivers/hardware_fault.hpp"
#include "horizon/drivers/v4l2/v4l2_device_camera.hpp"

namespace horizon::drivers::v4l2 {
namespace {

using testing::FakeV4l2Device;
using testing::kEofFlags;
using testing::kSoeFlags;
using Clock = std::chrono::steady_clock;
using std::chrono::microseconds;
using std::chrono::milliseconds;

constexpr double kExposureUs = 33000.0;
const cv::Size kSize(64, 48);

CameraSettings small(const std::string& pixel_format) {
  CameraSettings settings;
  settings.exposure_us = kExposureUs;
  settings.width = kSize.width;
  settings.height = kSize.height;
  settings.pixel_format = pixel_format;
  return settings;
}

struct Bench {
  explicit Bench(const std::string& pixel_format = "YUYV",
                 std::vector<std::uint32_t> formats = {V4L2_PIX_FMT_YUYV}) {
    fake->formats = std::move(formats);
    fake->sizes = {kSize};
    fake->row_padding = 32;  // like a driver that aligns rows
    camera->open();
    camera->configure(small(pixel_format));
  }
  std::shared_ptr<FakeV4l2Device> fake = std::make_shared<FakeV4l2Device>();
  std::unique_ptr<V4l2Camera> camera = std::make_unique<V4l2Camera>(fake, "/dev/video0");
};

cv::Mat1b ramp8() {
  cv::Mat1b values(kSize);
  for (int y = 0; y < values.rows; ++y) {
    for (int x = 0; x < values.cols; ++x) {
      values(y, x) = static_cast<std::uint8_t>((x * 4 + y) % 256);
    }
  }
  return values;
}

// V4L2 stamps buffers in microseconds.
Clock::time_point now_in_microseconds() {
  return std::chrono::floor<microseconds>(Clock::now());
}

template <typename Action>
HardwareFault fault_of(Action&& action) {
  try {
    action();
  } catch (const HardwareFault& fault) {
    return fault;
  }
  ADD_FAILURE() << "no HardwareFault thrown";
  return HardwareFault(FaultCode::IoError, "none");
}

void expect_equal(const cv::Mat& actual, const cv::Mat& wanted) {
  ASSERT_EQ(actual.type(), CV_16UC1);
  ASSERT_EQ(actual.size(), wanted.size());
  EXPECT_EQ(cv::countNonZero(actual != wanted), 0);
}

TEST(V4l2Capture, YuyvWithPaddedRowsGivesTheLumaTimes257) {
  Bench bench("YUYV");
  ASSERT_EQ(bench.fake->format().bytesperline, 64U * 2 + 32);
  cv::Mat1b values = ramp8();
  values(0, 0) = 255;
  values(5, 7) = 255;
  bench.fake->queue_pattern(values, Clock::now());
  const Frame frame = bench.camera->capture(milliseconds(500));
  cv::Mat wanted;
  values.convertTo(wanted, CV_16U, 257);
  expect_equal(frame.image, wanted);
  EXPECT_EQ(frame.metadata.saturated_pixels, cv::countNonZero(values == 255));
  EXPECT_EQ(frame.metadata.sequence, 0U);
}

TEST(V4l2Capture, GreyAndY16AreConvertedExactly) {
  Bench grey("GREY", {V4L2_PIX_FMT_GREY});
  const cv::Mat1b values = ramp8();
  grey.fake->queue_pattern(values, Clock::now());
  cv::Mat wanted;
  values.convertTo(wanted, CV_16U, 257);
  expect_equal(grey.camera->capture(milliseconds(500)).image, wanted);

  Bench y16("Y16", {V4L2_PIX_FMT_GREY, V4L2_PIX_FMT_Y16});
  cv::Mat1w codes(kSize);
  cv::randu(codes, 0, 65536);
  codes(3, 3) = 65535;
  y16.fake->queue_pattern(codes, Clock::now());
  const Frame frame = y16.camera->capture(milliseconds(500));
  expect_equal(frame.image, codes);
  EXPECT_EQ(frame.metadata.saturated_pixels, cv::countNonZero(codes == 65535));
}

TEST(V4l2Capture, MjpegIsDecodedToTheLumaWithinJpegTolerance) {
  Bench bench("MJPG", {V4L2_PIX_FMT_MJPEG});
  cv::Mat1b values(kSize, std::uint8_t{120});
  values(cv::Rect(8, 8, 16, 16)).setTo(200);
  bench.fake->queue_pattern(values, Clock::now());
  const Frame frame = bench.camera->capture(milliseconds(500));
  cv::Mat wanted;
  values.convertTo(wanted, CV_16U, 257);
  cv::Mat difference;
  cv::absdiff(frame.image, wanted, difference);
  double worst = 0;
  cv::minMaxLoc(difference, nullptr, &worst);
  EXPECT_LE(worst, 2 * 257.0) << "flat 8x8 blocks survive quality-100 JPEG within 2 codes";
}

TEST(V4l2Capture, NoFrameWithinTheTimeoutIsAFrameTimeoutNamingTheDevice) {
  Bench bench;
  const HardwareFault fault = fault_of([&] { bench.camera->capture(milliseconds(150)); });
  EXPECT_EQ(fault.code(), FaultCode::FrameTimeout);
  EXPECT_NE(std::string(fault.what()).find("/dev/video0 sent no frame within 150 ms"),
            std::string::npos)
      << fault.what();
  EXPECT_GT(bench.fake->last_poll_timeout_ms(), 0);
  EXPECT_LE(bench.fake->last_poll_timeout_ms(), 150);
}

TEST(V4l2Capture, AWakeupWithoutAFrameIsRetried) {
  Bench bench;
  bench.fake->spurious_wakeups = 1;
  bench.fake->queue_pattern(ramp8(), Clock::now());
  bench.fake->calls.clear();
  bench.camera->capture(milliseconds(500));
  const std::vector<std::string> expected{"poll", "DQBUF", "poll", "DQBUF", "QBUF 0"};
  EXPECT_EQ(bench.fake->calls, expected);
}

TEST(V4l2Capture, ACorruptBufferIsAFrameDroppedAndTheBufferGoesBack) {
  Bench bench;
  bench.fake->queue_pattern(ramp8(), Clock::now(), kSoeFlags | V4L2_BUF_FLAG_ERROR);
  bench.fake->queue_pattern(ramp8(), Clock::now());
  bench.fake->calls.clear();
  EXPECT_EQ(fault_of([&] { bench.camera->capture(milliseconds(500)); }).code(),
            FaultCode::FrameDropped);
  const std::vector<std::string> expected{"poll", "DQBUF", "QBUF 0"};
  EXPECT_EQ(bench.fake->calls, expected);
  EXPECT_EQ(bench.camera->capture(milliseconds(500)).metadata.sequence, 1U);
}

TEST(V4l2Capture, AShortFrameIsAFrameDroppedAndTheBufferGoesBack) {
  Bench bench;
  bench.fake->queue_frame({std::vector<std::uint8_t>(100, 7), Clock::now(), kSoeFlags});
  bench.fake->calls.clear();
  const HardwareFault fault = fault_of([&] { bench.camera->capture(milliseconds(500)); });
  EXPECT_EQ(fault.code(), FaultCode::FrameDropped);
  EXPECT_NE(std::string(fault.what()).find("incomplete"), std::string::npos) << fault.what();
  EXPECT_EQ(bench.fake->calls.back(), "QBUF 0");
}

TEST(V4l2Capture, AnUnpluggedCameraIsDeviceGoneAndStillReleasesItsResources) {
  Bench bench;
  bench.fake->unplug();
  const HardwareFault fault = fault_of([&] { bench.camera->capture(milliseconds(500)); });
  EXPECT_EQ(fault.code(), FaultCode::DeviceGone);
  EXPECT_STREQ(fault.what(), "the camera /dev/video0 disappeared; check its USB cable");
  bench.camera.reset();
  EXPECT_EQ(bench.fake->mapped_buffers(), 0U);
  EXPECT_FALSE(bench.fake->is_open());
}

TEST(V4l2Capture, UnpluggedBetweenDequeueAndRequeueIsDeviceGone) {
  Bench bench;
  bench.fake->queue_pattern(ramp8(), Clock::now());
  bench.fake->queue_pattern(ramp8(), Clock::now());
  bench.camera->capture(milliseconds(500));
  bench.fake->unplug();
  EXPECT_EQ(fault_of([&] { bench.camera->capture(milliseconds(500)); }).code(),
            FaultCode::DeviceGone);
}

TEST(V4l2Capture, UnpluggedWhileHoldingABufferIsDeviceGoneAtTheRequeue) {
  Bench bench;
  bench.fake->queue_pattern(ramp8(), Clock::now());
  bench.fake->unplug_after_next_dequeue = true;
  bench.fake->calls.clear();
  EXPECT_EQ(fault_of([&] { bench.camera->capture(milliseconds(500)); }).code(),
            FaultCode::DeviceGone);
  const std::vector<std::string> expected{"poll", "DQBUF", "QBUF 0"};
  EXPECT_EQ(bench.fake->calls, expected);
}

TEST(V4l2Capture, AStartOfExposureStampIsTakenAsIs) {
  Bench bench;
  const auto stamp = Clock::time_point(std::chrono::seconds(1000) + microseconds(123456));
  bench.fake->queue_pattern(ramp8(), stamp, kSoeFlags);
  EXPECT_EQ(bench.camera->capture(milliseconds(500)).metadata.timestamp, stamp);
  EXPECT_NE(bench.camera->describe().find("timestamps: start of exposure"), std::string::npos);
}

TEST(V4l2Capture, AnEndOfFrameStampHasTheExposureSubtracted) {
  Bench bench;
  const auto stamp = Clock::time_point(std::chrono::seconds(1000) + microseconds(123456));
  bench.fake->queue_pattern(ramp8(), stamp, kEofFlags);
  EXPECT_EQ(bench.camera->capture(milliseconds(500)).metadata.timestamp,
            stamp - microseconds(33000));
  EXPECT_NE(bench.camera->describe().find("end of frame minus exposure"), std::string::npos);
}

TEST(V4l2Capture, WithoutAMonotonicStampTheDequeueTimeMinusTheExposureIsUsed) {
  Bench bench;
  const auto meaningless = Clock::time_point(std::chrono::seconds(5));
  bench.fake->queue_pattern(ramp8(), meaningless, V4L2_BUF_FLAG_TIMESTAMP_UNKNOWN);
  const auto before = Clock::now();
  const Frame frame = bench.camera->capture(milliseconds(500));
  const auto after = Clock::now();
  EXPECT_GE(frame.metadata.timestamp, before - microseconds(33000));
  EXPECT_LE(frame.metadata.timestamp, after - microseconds(33000));
  EXPECT_NE(bench.camera->describe().find("dequeue time minus exposure"), std::string::npos);
}

TEST(V4l2Capture, GrabSettledDropsTheFrameExposedBeforeTheLampSettled) {
  Bench bench;
  const auto start = now_in_microseconds();
  bench.fake->queue_pattern(cv::Mat1b(kSize, std::uint8_t{10}), start, kSoeFlags);
  bench.fake->queue_pattern(cv::Mat1b(kSize, std::uint8_t{90}), start + milliseconds(40),
                            kSoeFlags);
  GrabRequest request;
  request.not_before = start + milliseconds(20);
  const GrabbedImage grabbed = grab_settled(*bench.camera, request);
  EXPECT_EQ(grabbed.frames_dropped, 1);
  EXPECT_EQ(grabbed.frame.image.at<std::uint16_t>(0, 0), 90 * 257);
  EXPECT_EQ(grabbed.frame.metadata.timestamp, start + milliseconds(40));
}

TEST(V4l2Capture, GrabSettledDropsAnEndOfFrameStampWhoseExposureBeganTooEarly) {
  // Stamped 10 ms after the lamp settled, but its 33 ms exposure began 23 ms before.
  Bench bench;
  const auto settled = now_in_microseconds();
  bench.fake->queue_pattern(cv::Mat1b(kSize, std::uint8_t{10}), settled + milliseconds(10),
                            kEofFlags);
  bench.fake->queue_pattern(cv::Mat1b(kSize, std::uint8_t{90}), settled + milliseconds(43),
                            kEofFlags);
  GrabRequest request;
  request.not_before = settled;
  const GrabbedImage grabbed = grab_settled(*bench.camera, request);
  EXPECT_EQ(grabbed.frames_dropped, 1);
  EXPECT_EQ(grabbed.frame.image.at<std::uint16_t>(0, 0), 90 * 257);
}

TEST(V4l2Capture, GrabSettledAveragesFramesThroughTheRequeuedBuffers) {
  // More frames than buffers: each capture must hand its buffer back.
  Bench bench;
  const auto start = now_in_microseconds();
  for (int i = 0; i < 6; ++i) {
    bench.fake->queue_pattern(cv::Mat1b(kSize, static_cast<std::uint8_t>(10 * (i + 1))),
                              start + milliseconds(33 * i), kSoeFlags);
  }
  GrabRequest request;
  request.not_before = start;
  request.extra_frames_to_discard = 1;
  request.frames_to_average = 5;
  const GrabbedImage grabbed = grab_settled(*bench.camera, request);
  EXPECT_EQ(grabbed.frames_dropped, 1);
  EXPECT_EQ(grabbed.frames_averaged, 5);
  EXPECT_EQ(grabbed.frame.image.at<std::uint16_t>(7, 7), 40 * 257);  // mean of 20..60
}

TEST(V4l2Capture, CaptureBeforeConfigureIsAProgrammingError) {
  auto fake = std::make_shared<FakeV4l2Device>();
  V4l2Camera camera(fake, "/dev/video0");
  EXPECT_THROW(camera.capture(milliseconds(10)), std::logic_error);
  camera.open();
  EXPECT_THROW(camera.capture(milliseconds(10)), std::logic_error);
}

}  // namespace
}  // namespace horizon::drivers::v4l2
