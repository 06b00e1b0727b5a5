// The V4L2 camera against a fake device: the exact ioctl sequence, the manual
// controls, the refusals, capture and its faults.

#include <gtest/gtest.h>

#include <algorithm>

#include "fakes/fake_v4l2_device.hpp"
#include "horizon/drivers/hardware_fault.hpp"
#include "horizon/drivers/v4l2/v4l2_device_camera.hpp"

namespace horizon::drivers::v4l2 {
namespace {

using testing::FakeV4l2Device;
using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

CameraSettings hd_yuyv(double exposure_us = 33000.0) {
  CameraSettings settings;
  settings.exposure_us = exposure_us;
  settings.gain = 1.0;
  settings.width = 1280;
  settings.height = 720;
  settings.pixel_format = "YUYV";
  return settings;
}

struct Bench {
  std::shared_ptr<FakeV4l2Device> fake = std::make_shared<FakeV4l2Device>();
  std::unique_ptr<V4l2Camera> camera = std::make_unique<V4l2Camera>(fake, "/dev/video0");

  void start(const CameraSettings& settings = hd_yuyv()) {
    camera->open();
    camera->configure(settings);
  }
};

std::ptrdiff_t position(const std::vector<std::string>& calls, const std::string& call) {
  const auto found = std::find(calls.begin(), calls.end(), call);
  return found == calls.end() ? -1 : found - calls.begin();
}

bool contains(const std::vector<std::string>& calls, const std::string& call) {
  return position(calls, call) >= 0;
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

TEST(V4l2Camera, OpenConfigureAndStreamMakeTheseCallsInOrder) {
  Bench bench;
  bench.start();
  const std::vector<std::string> expected{
      "open /dev/video0",
      "QUERYCAP",
      "ENUM_FMT 0",
      "ENUM_FMT 1",
      "ENUM_FMT 2",
      "G_FMT",
      "S_FMT YUYV 1280x720",
      "QUERYCTRL EXPOSURE_AUTO",
      "QUERYMENU EXPOSURE_AUTO 1",
      "S_CTRL EXPOSURE_AUTO=1",
      "G_CTRL EXPOSURE_AUTO",
      "QUERYCTRL EXPOSURE_ABSOLUTE",
      "S_CTRL EXPOSURE_ABSOLUTE=330",
      "G_CTRL EXPOSURE_ABSOLUTE",
      "QUERYCTRL AUTOGAIN",
      "QUERYCTRL GAIN",
      "S_CTRL GAIN=1",
      "G_CTRL GAIN",
      "QUERYCTRL AUTO_WHITE_BALANCE",
      "S_CTRL AUTO_WHITE_BALANCE=0",
      "G_CTRL AUTO_WHITE_BALANCE",
      "REQBUFS 4",
      "QUERYBUF 0",
      "mmap 0",
      "QUERYBUF 1",
      "mmap 1",
      "QUERYBUF 2",
      "mmap 2",
      "QUERYBUF 3",
      "mmap 3",
      "QBUF 0",
      "QBUF 1",
      "QBUF 2",
      "QBUF 3",
      "STREAMON",
  };
  EXPECT_EQ(bench.fake->calls, expected);
  EXPECT_TRUE(bench.fake->streaming());
  EXPECT_EQ(bench.fake->mapped_buffers(), 4U);
}

TEST(V4l2Camera, CaptureThenDestructionRequeueAndReleaseEverything) {
  Bench bench;
  bench.start();
  bench.fake->queue_pattern(cv::Mat1b(720, 1280, std::uint8_t{10}), Clock::now());
  bench.fake->calls.clear();
  bench.camera->capture(milliseconds(500));
  bench.camera.reset();
  const std::vector<std::string> expected{
      "poll",     "DQBUF",    "QBUF 0",   "STREAMOFF", "munmap 0",
      "munmap 1", "munmap 2", "munmap 3", "REQBUFS 0", "close",
  };
  EXPECT_EQ(bench.fake->calls, expected);
  EXPECT_EQ(bench.fake->mapped_buffers(), 0U);
  EXPECT_EQ(bench.fake->allocated_buffers(), 0U);
  EXPECT_FALSE(bench.fake->is_open());
}

TEST(V4l2Camera, ExposureIsLockedInHundredMicrosecondUnitsAfterManualMode) {
  Bench bench;
  bench.start(hd_yuyv(33000.0));
  EXPECT_EQ(bench.fake->control_value(V4L2_CID_EXPOSURE_AUTO), V4L2_EXPOSURE_MANUAL);
  EXPECT_EQ(bench.fake->control_value(V4L2_CID_EXPOSURE_ABSOLUTE), 330);
  EXPECT_LT(position(bench.fake->calls, "S_CTRL EXPOSURE_AUTO=1"),
            position(bench.fake->calls, "S_CTRL EXPOSURE_ABSOLUTE=330"))
      << "uvcvideo ignores the exposure time while an automatic mode is on";
  EXPECT_EQ(bench.fake->control_value(V4L2_CID_AUTO_WHITE_BALANCE), 0);
  EXPECT_EQ(bench.fake->control_value(V4L2_CID_GAIN), 1);
  EXPECT_EQ(bench.camera->settings().exposure_us, 33000.0);
  EXPECT_EQ(bench.camera->settings().gain, 1.0);
  bench.fake->queue_pattern(cv::Mat1b(720, 1280, std::uint8_t{10}), Clock::now());
  EXPECT_EQ(bench.camera->capture(milliseconds(500)).metadata.exposure_us, 33000.0);
}

TEST(V4l2Camera, ExposureIsClampedToTheControlsRangeAndStepAndReportedAsApplied) {
  Bench bench;
  auto& query = bench.fake->controls[V4L2_CID_EXPOSURE_ABSOLUTE].query;
  query.minimum = 10;
  query.maximum = 500;
  query.step = 4;
  bench.start(hd_yuyv(100000.0));  // 1000 units: above the maximum, which is off the grid
  EXPECT_EQ(bench.fake->control_value(V4L2_CID_EXPOSURE_ABSOLUTE), 498);
  EXPECT_EQ(bench.camera->settings().exposure_us, 49800.0);
  EXPECT_NE(bench.camera->describe().find("manual exposure 49800 us (100000 us requested"),
            std::string::npos)
      << bench.camera->describe();
  bench.camera->configure(hd_yuyv(1234.0));  // 12.34 units -> 14 on the grid 10, 14, ...
  EXPECT_EQ(bench.fake->control_value(V4L2_CID_EXPOSURE_ABSOLUTE), 14);
  bench.fake->queue_pattern(cv::Mat1b(720, 1280, std::uint8_t{10}), Clock::now());
  EXPECT_EQ(bench.camera->capture(milliseconds(500)).metadata.exposure_us, 1400.0);
}

TEST(V4l2Camera, AutoGainGoesOffBeforeTheGainIsSetAndAbsentControlsAreSkipped) {
  Bench bench;
  auto& autogain = bench.fake->controls[V4L2_CID_AUTOGAIN];
  autogain.query.id = V4L2_CID_AUTOGAIN;
  autogain.query.type = V4L2_CTRL_TYPE_BOOLEAN;
  autogain.query.maximum = 1;
  autogain.value = 1;
  bench.fake->controls.erase(V4L2_CID_AUTO_WHITE_BALANCE);
  CameraSettings settings = hd_yuyv();
  settings.gain = 300.0;  // raw units, above the range 0..255
  bench.start(settings);
  const auto& calls = bench.fake->calls;
  EXPECT_LT(position(calls, "S_CTRL AUTOGAIN=0"), position(calls, "S_CTRL GAIN=255"));
  EXPECT_EQ(bench.fake->control_value(V4L2_CID_AUTOGAIN), 0);
  EXPECT_EQ(bench.camera->settings().gain, 255.0);
  EXPECT_FALSE(contains(calls, "S_CTRL AUTO_WHITE_BALANCE=0"));
  EXPECT_NE(bench.camera->describe().find("no automatic white balance"), std::string::npos);
}

TEST(V4l2Camera, ACameraWithoutGainStillWorks) {
  Bench bench;
  bench.fake->controls.erase(V4L2_CID_GAIN);
  bench.start();
  EXPECT_FALSE(contains(bench.fake->calls, "S_CTRL GAIN=1"));
  EXPECT_EQ(bench.camera->settings().gain, 1.0);
  EXPECT_TRUE(bench.fake->streaming());
}

TEST(V4l2Camera, ACameraWithOnlyAutomaticExposureIsRefused) {
  Bench bench;
  bench.fake->allow_only_auto_exposure();
  bench.camera->open();
  const HardwareFault fault = fault_of([&] { bench.camera->configure(hd_yuyv()); });
  EXPECT_EQ(fault.code(), FaultCode::Unsupported);
  EXPECT_NE(std::string(fault.what()).find("/dev/video0 offers only automatic exposure"),
            std::string::npos)
      << fault.what();
  EXPECT_TRUE(contains(bench.fake->calls, "QUERYMENU EXPOSURE_AUTO 1"));
  EXPECT_FALSE(contains(bench.fake->calls, "S_CTRL EXPOSURE_AUTO=1"));
  EXPECT_FALSE(contains(bench.fake->calls, "REQBUFS 4")) << "no streaming without locked exposure";
  EXPECT_FALSE(bench.fake->streaming());
  EXPECT_THROW(bench.camera->capture(milliseconds(10)), std::logic_error)
      << "a camera whose configuration failed is not configured";
}

TEST(V4l2Camera, ACameraWithoutExposureControlsIsRefused) {
  for (const std::uint32_t missing : {V4L2_CID_EXPOSURE_AUTO, V4L2_CID_EXPOSURE_ABSOLUTE}) {
    Bench bench;
    bench.fake->controls.erase(missing);
    bench.camera->open();
    const HardwareFault fault = fault_of([&] { bench.camera->configure(hd_yuyv()); });
    EXPECT_EQ(fault.code(), FaultCode::Unsupported) << testing::control_name(missing);
    EXPECT_NE(std::string(fault.what()).find("exposure cannot be locked"), std::string::npos);
    EXPECT_FALSE(bench.fake->streaming());
  }
}

TEST(V4l2Camera, AnAutomaticModeThatDoesNotSwitchOffIsAReadBackMismatch) {
  Bench bench;
  bench.fake->controls[V4L2_CID_AUTO_WHITE_BALANCE].ignores_writes = true;
  bench.camera->open();
  const HardwareFault fault = fault_of([&] { bench.camera->configure(hd_yuyv()); });
  EXPECT_EQ(fault.code(), FaultCode::ReadBackMismatch);
  EXPECT_NE(std::string(fault.what()).find("AUTO_WHITE_BALANCE"), std::string::npos);
}

TEST(V4l2Camera, AMetadataNodeOrANodeWithoutStreamingIsRefusedAtOpen) {
  Bench metadata;
  metadata.fake->device_caps = V4L2_CAP_META_CAPTURE | V4L2_CAP_STREAMING;
  const HardwareFault wrong_node = fault_of([&] { metadata.camera->open(); });
  EXPECT_EQ(wrong_node.code(), FaultCode::DeviceNotFound);
  EXPECT_NE(std::string(wrong_node.what()).find("metadata node"), std::string::npos);

  Bench no_streaming;
  no_streaming.fake->device_caps = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_READWRITE;
  EXPECT_EQ(fault_of([&] { no_streaming.camera->open(); }).code(), FaultCode::Unsupported);
  no_streaming.camera.reset();
  EXPECT_FALSE(no_streaming.fake->is_open()) << "a refused device is closed again";
}

TEST(V4l2Camera, AFormatTheDeviceDoesNotOfferIsRefusedNamingWhatItOffers) {
  Bench bench;
  bench.camera->open();
  CameraSettings settings = hd_yuyv();
  settings.pixel_format = "Y16";
  const HardwareFault fault = fault_of([&] { bench.camera->configure(settings); });
  EXPECT_EQ(fault.code(), FaultCode::Unsupported);
  EXPECT_NE(std::string(fault.what()).find("it offers YUYV, MJPG"), std::string::npos)
      << fault.what();
  EXPECT_FALSE(contains(bench.fake->calls, "S_FMT Y16  1280x720"));
}

TEST(V4l2Camera, WithoutAConfiguredFormatMjpegIsTheLastResort) {
  Bench both;
  both.fake->formats = {V4L2_PIX_FMT_MJPEG, V4L2_PIX_FMT_YUYV};
  CameraSettings any = hd_yuyv();
  any.pixel_format.clear();
  both.start(any);
  EXPECT_EQ(both.camera->settings().pixel_format, "YUYV");

  Bench mjpeg_only;
  mjpeg_only.fake->formats = {V4L2_PIX_FMT_MJPEG};
  mjpeg_only.start(any);
  EXPECT_EQ(mjpeg_only.camera->settings().pixel_format, "MJPG");
}

TEST(V4l2Camera, ASizeTheDriverAdjustsIsAcceptedAndReported) {
  Bench bench;
  CameraSettings settings = hd_yuyv();
  settings.width = 1920;
  settings.height = 1080;
  bench.start(settings);
  EXPECT_TRUE(contains(bench.fake->calls, "S_FMT YUYV 1920x1080"));
  EXPECT_EQ(bench.camera->settings().width, 1280);
  EXPECT_EQ(bench.camera->settings().height, 720);
  EXPECT_NE(bench.camera->describe().find("YUYV 1280x720 (1920x1080 requested"), std::string::npos)
      << bench.camera->describe();
  bench.fake->queue_pattern(cv::Mat1b(720, 1280, std::uint8_t{3}), Clock::now());
  EXPECT_EQ(bench.camera->capture(milliseconds(500)).image.size(), cv::Size(1280, 720));
}

TEST(V4l2Camera, WithoutAConfiguredSizeTheCurrentOneIsKept) {
  Bench bench;
  CameraSettings settings = hd_yuyv();
  settings.width = 0;
  settings.height = 0;
  bench.start(settings);
  EXPECT_TRUE(contains(bench.fake->calls, "S_FMT YUYV 640x480"));
  EXPECT_EQ(bench.camera->settings().width, 640);
}

TEST(V4l2Camera, ConfiguringAgainStopsTheStreamFirst) {
  Bench bench;
  bench.start();
  bench.fake->calls.clear();
  bench.camera->configure(hd_yuyv(10000.0));
  const auto& calls = bench.fake->calls;
  EXPECT_LT(position(calls, "STREAMOFF"), position(calls, "S_FMT YUYV 1280x720"));
  EXPECT_LT(position(calls, "REQBUFS 0"), position(calls, "S_FMT YUYV 1280x720"));
  EXPECT_EQ(bench.fake->control_value(V4L2_CID_EXPOSURE_ABSOLUTE), 100);
  EXPECT_TRUE(bench.fake->streaming());
}

}  // namespace
}  // namespace horizon::drivers::v4l2
