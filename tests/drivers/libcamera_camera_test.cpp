// The libcamera camera's logic (LibcameraCamera) against a fake libcamera
// behind the StillCameraPort seam: camera choice, stream choice, the controls
// of every request, verification from each frame's metadata, faults.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "fakes/fake_libcamera_port.hpp"
#include "horizon/drivers/frame_grabber.hpp"
#include "horizon/drivers/hardware_fault.hpp"
#include "horizon/drivers/libcamera/libcamera_still_camera.hpp"

namespace horizon::drivers {
namespace {

using fakes::FakeLibcameraEvent;
using fakes::FakeLibcameraSensor;
using fakes::FakeLibcameraState;
using std::chrono::microseconds;
using std::chrono::milliseconds;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

CameraSettings settings_of(double exposure_us, double gain, int width = 0, int height = 0) {
  CameraSettings settings;
  settings.exposure_us = exposure_us;
  settings.gain = gain;
  settings.width = width;
  settings.height = height;
  return settings;
}

template <typename Call>
HardwareFault fault_of(Call&& call) {
  try {
    call();
  } catch (const HardwareFault& fault) {
    return fault;
  }
  ADD_FAILURE() << "no HardwareFault thrown";
  return HardwareFault(FaultCode::IoError, "none");
}

class LibcameraCameraTest : public ::testing::Test {
 protected:
  std::unique_ptr<LibcameraCamera> make(std::string camera_id = "") {
    config::LibcameraCamera params;
    params.camera_id = std::move(camera_id);
    return std::make_unique<LibcameraCamera>(params, fakes::make_fake_port(state));
  }

  // Opens and configures the only camera, then forgets the calls so far.
  std::unique_ptr<LibcameraCamera> streaming(double exposure_us = 20000.0, double gain = 2.0) {
    auto camera = make();
    camera->open();
    camera->configure(settings_of(exposure_us, gain));
    state->calls.clear();
    return camera;
  }

  std::vector<std::string> calls_from(std::size_t first) const {
    return {state->calls.begin() + static_cast<std::ptrdiff_t>(first), state->calls.end()};
  }

  std::shared_ptr<FakeLibcameraState> state = std::make_shared<FakeLibcameraState>();
};

// ---- choosing the camera --------------------------------------------------

TEST_F(LibcameraCameraTest, OpensTheOnlyCameraAndReadsItsControls) {
  state->cameras = {fakes::fake_mono_sensor()};
  auto camera = make();
  camera->open();
  EXPECT_THAT(state->calls,
              ElementsAre("camera_ids", "acquire " + state->cameras[0].id, "controls"));
  EXPECT_EQ(camera->camera_id(), state->cameras[0].id);
  EXPECT_EQ(camera->describe(), "libcamera camera '" + state->cameras[0].id + "'");
}

TEST_F(LibcameraCameraTest, OpensTheCameraNamedInTheConfigAmongSeveral) {
  state->cameras = {fakes::fake_mono_sensor(), fakes::fake_colour_sensor()};
  auto camera = make(state->cameras[1].id);
  camera->open();
  EXPECT_THAT(state->calls,
              ElementsAre("camera_ids", "acquire " + state->cameras[1].id, "controls"));
}

TEST_F(LibcameraCameraTest, SeveralCamerasAndNoIdIsAnErrorListingTheirIds) {
  state->cameras = {fakes::fake_mono_sensor(), fakes::fake_colour_sensor()};
  auto camera = make();
  const HardwareFault fault = fault_of([&] { camera->open(); });
  EXPECT_EQ(fault.code(), FaultCode::DeviceNotFound);
  EXPECT_THAT(fault.what(), HasSubstr("found 2 cameras"));
  EXPECT_THAT(fault.what(), HasSubstr("'" + state->cameras[0].id + "'"));
  EXPECT_THAT(fault.what(), HasSubstr("'" + state->cameras[1].id + "'"));
  EXPECT_THAT(state->calls, ElementsAre("camera_ids"));  // nothing acquired
}

TEST_F(LibcameraCameraTest, NoCameraIsDeviceNotFoundWithWhatToCheck) {
  auto camera = make();
  const HardwareFault fault = fault_of([&] { camera->open(); });
  EXPECT_EQ(fault.code(), FaultCode::DeviceNotFound);
  EXPECT_STREQ(fault.what(),
               "no camera found by libcamera; check the ribbon cable and that the camera is "
               "enabled");
  EXPECT_EQ(camera->describe(), "libcamera camera (not open)");
}

TEST_F(LibcameraCameraTest, AnUnknownIdNamesTheCamerasFound) {
  state->cameras = {fakes::fake_mono_sensor()};
  auto camera = make("/base/soc/i2c0mux/i2c@0/ov5647@36");
  const HardwareFault fault = fault_of([&] { camera->open(); });
  EXPECT_EQ(fault.code(), FaultCode::DeviceNotFound);
  EXPECT_THAT(fault.what(), HasSubstr("no camera '/base/soc/i2c0mux/i2c@0/ov5647@36'"));
  EXPECT_THAT(fault.what(), HasSubstr(state->cameras[0].id));
}

TEST_F(LibcameraCameraTest, ACameraHeldByAnotherProgramIsBusy) {
  state->cameras = {fakes::fake_mono_sensor()};
  state->busy = {state->cameras[0].id};
  auto camera = make();
  EXPECT_EQ(fault_of([&] { camera->open(); }).code(), FaultCode::DeviceBusy);
  EXPECT_THAT(state->calls, ElementsAre("camera_ids", "acquire " + state->cameras[0].id));
}

TEST_F(LibcameraCameraTest, ACameraThatCannotLockExposureIsRefusedAndReleased) {
  FakeLibcameraSensor sensor = fakes::fake_mono_sensor();
  sensor.controls.exposure_time_us.reset();
  state->cameras = {sensor};
  auto camera = make();
  const HardwareFault fault = fault_of([&] { camera->open(); });
  EXPECT_EQ(fault.code(), FaultCode::Unsupported);
  EXPECT_THAT(fault.what(), HasSubstr("cannot fix its exposure and gain"));
  EXPECT_THAT(state->calls,
              ElementsAre("camera_ids", "acquire " + sensor.id, "controls", "release"));
  EXPECT_TRUE(state->busy.empty());
}

// ---- choosing the stream and the controls ---------------------------------

TEST_F(LibcameraCameraTest, AMonoSensorStreamsRawAndEveryRequestFixesExposureAndGain) {
  state->cameras = {fakes::fake_mono_sensor()};
  auto camera = make();
  camera->open();
  camera->configure(settings_of(20000.0, 2.0));
  const std::string fixed =
      "ae=0 exposure=20000 gain=2.000000 manual_modes=0 awb_off=0 unit_colour_gains=0";
  EXPECT_THAT(calls_from(3),
              ElementsAre("offer Raw", "offer StillCapture", "configure Raw R10 0x0", "controls",
                          "start " + fixed, "queue 0", "queue 1", "queue 2", "queue 3"));
  ASSERT_EQ(state->queued_controls.size(), 4U);
  for (const RequestControls& controls : state->queued_controls) {
    EXPECT_FALSE(controls.ae_enable);
    EXPECT_EQ(controls.exposure_time_us, 20000);
    EXPECT_EQ(controls.analogue_gain, 2.0F);
  }
  EXPECT_EQ(camera->settings().pixel_format, "R10");
  EXPECT_EQ(camera->settings().width, 146);
  EXPECT_EQ(camera->settings().height, 109);
  EXPECT_EQ(camera->describe(), "libcamera camera '" + state->cameras[0].id + "' (R10 146x109)");
}

TEST_F(LibcameraCameraTest, AColourSensorStreamsTheLumaOfStillCaptureWithAwbOff) {
  state->cameras = {fakes::fake_colour_sensor()};
  auto camera = make();
  camera->open();
  camera->configure(settings_of(12345.6, 1.5, 160, 120));
  EXPECT_EQ(state->calls.at(5), "configure StillCapture YUV420 160x120");
  EXPECT_EQ(state->calls.at(7),
            "start ae=0 exposure=12346 gain=1.500000 manual_modes=0 awb_off=1 "
            "unit_colour_gains=1");
  EXPECT_EQ(camera->stream().pixel_format, "YUV420");
}

TEST_F(LibcameraCameraTest, CamerasWithTheModeControlsAreSetToManual) {
  FakeLibcameraSensor sensor = fakes::fake_mono_sensor();
  sensor.controls.ae_enable = false;  // libcamera 0.5 cameras may list only the modes
  sensor.controls.exposure_time_mode = true;
  sensor.controls.analogue_gain_mode = true;
  state->cameras = {sensor};
  auto camera = make();
  camera->open();
  camera->configure(settings_of(20000.0, 1.0));
  EXPECT_TRUE(camera->request_controls().set_manual_modes);
  EXPECT_FALSE(camera->request_controls().ae_enable);
  ASSERT_TRUE(state->start_controls);
  EXPECT_TRUE(state->start_controls->set_manual_modes);
}

TEST_F(LibcameraCameraTest, AnExplicitPixelFormatPicksTheRoleThatOffersIt) {
  state->cameras = {fakes::fake_mono_sensor()};
  auto camera = make();
  camera->open();
  CameraSettings settings = settings_of(20000.0, 1.0);
  settings.pixel_format = "NV12";
  camera->configure(settings);
  EXPECT_EQ(state->calls.at(5), "configure StillCapture NV12 0x0");
  settings.pixel_format = "XRGB8888";
  const HardwareFault fault = fault_of([&] { camera->configure(settings); });
  EXPECT_EQ(fault.code(), FaultCode::Unsupported);
  EXPECT_THAT(fault.what(), HasSubstr("cannot deliver XRGB8888 as grey"));
}

TEST_F(LibcameraCameraTest, AdjustmentsByValidateAreWhatSettingsReport) {
  state->cameras = {fakes::fake_colour_sensor()};
  auto camera = make();
  camera->open();
  camera->configure(settings_of(20000.0, 1.0, 1000, 700));
  EXPECT_EQ(state->applied.status, ConfigurationStatus::Adjusted);
  EXPECT_EQ(camera->settings().width, 406);
  EXPECT_EQ(camera->settings().height, 304);
}

TEST_F(LibcameraCameraTest, ACameraWithoutAGreyFormatIsRefusedAndReleased) {
  FakeLibcameraSensor sensor = fakes::fake_colour_sensor();
  sensor.still = StreamOffer{{"XBGR8888"}, "XBGR8888", 406, 304};
  state->cameras = {sensor};
  auto camera = make();
  camera->open();
  const HardwareFault fault = fault_of([&] { camera->configure(settings_of(20000.0, 1.0)); });
  EXPECT_EQ(fault.code(), FaultCode::Unsupported);
  EXPECT_THAT(fault.what(), HasSubstr("offers no grey format"));
  EXPECT_THAT(fault.what(), HasSubstr("'SRGGB12_CSI2P'"));
  EXPECT_EQ(state->calls.back(), "release");
}

TEST_F(LibcameraCameraTest, ARefusedRawStreamFallsBackToTheLuma) {
  state->cameras = {fakes::fake_mono_sensor()};
  state->cameras[0].rejected_roles = {StreamRole::Raw};
  auto camera = make();
  camera->open();
  camera->configure(settings_of(20000.0, 1.0));
  EXPECT_THAT(
      std::vector<std::string>(state->calls.begin() + 5, state->calls.begin() + 8),
      ElementsAre("configure Raw R10 0x0", "configure StillCapture YUV420 0x0", "controls"));
  EXPECT_EQ(camera->stream().pixel_format, "YUV420");
}

TEST_F(LibcameraCameraTest, ACameraThatRefusesEveryGreyConfigurationIsRefused) {
  state->cameras = {fakes::fake_mono_sensor()};
  state->cameras[0].rejected_roles = {StreamRole::Raw, StreamRole::StillCapture};
  auto camera = make();
  camera->open();
  const HardwareFault fault = fault_of([&] { camera->configure(settings_of(20000.0, 1.0)); });
  EXPECT_EQ(fault.code(), FaultCode::Unsupported);
  EXPECT_THAT(fault.what(), HasSubstr("accepts no grey configuration (Raw R10 0x0 refused; "
                                      "StillCapture YUV420 0x0 refused)"));
  EXPECT_EQ(state->calls.back(), "release");
}

TEST_F(LibcameraCameraTest, AFormatChangedToColourByValidateIsNotTaken) {
  state->cameras = {fakes::fake_colour_sensor()};
  state->cameras[0].forced_format = "XBGR8888";
  auto camera = make();
  camera->open();
  const HardwareFault fault = fault_of([&] { camera->configure(settings_of(20000.0, 1.0)); });
  EXPECT_EQ(fault.code(), FaultCode::Unsupported);
  EXPECT_THAT(fault.what(), HasSubstr("StillCapture YUV420 0x0 changed to XBGR8888"));
}

TEST_F(LibcameraCameraTest, AnExposureOutsideTheSensorsRangeIsRefusedWithTheRange) {
  state->cameras = {fakes::fake_mono_sensor()};
  auto camera = make();
  camera->open();
  const HardwareFault fault = fault_of([&] { camera->configure(settings_of(20.0, 1.0)); });
  EXPECT_EQ(fault.code(), FaultCode::Unsupported);
  EXPECT_THAT(fault.what(), HasSubstr("takes exposures of 29 to 15534385 us"));
  EXPECT_THAT(fault.what(), HasSubstr("asks for 20 us"));
  EXPECT_THAT(calls_from(state->calls.size() - 2), ElementsAre("controls", "release"));
}

TEST_F(LibcameraCameraTest, AGainOutsideTheSensorsRangeIsRefused) {
  state->cameras = {fakes::fake_mono_sensor()};
  auto camera = make();
  camera->open();
  const HardwareFault fault = fault_of([&] { camera->configure(settings_of(20000.0, 32.0)); });
  EXPECT_EQ(fault.code(), FaultCode::Unsupported);
  EXPECT_THAT(fault.what(), HasSubstr("analogue gains of 1 to 16"));
}

TEST_F(LibcameraCameraTest, ConfiguringAgainStopsTheStreamFirst) {
  state->cameras = {fakes::fake_mono_sensor()};
  auto camera = streaming();
  camera->configure(settings_of(10000.0, 1.0));
  EXPECT_THAT(
      state->calls,
      ElementsAre("stop", "offer Raw", "offer StillCapture", "configure Raw R10 0x0", "controls",
                  "start ae=0 exposure=10000 gain=1.000000 manual_modes=0 awb_off=0 "
                  "unit_colour_gains=0",
                  "queue 0", "queue 1", "queue 2", "queue 3"));
}

// ---- capturing --------------------------------------------------------------

TEST_F(LibcameraCameraTest, CaptureReturnsTheVerifiedFrameAndRequeuesItsBuffer) {
  state->cameras = {fakes::fake_mono_sensor()};
  auto camera = streaming(20000.0, 2.0);
  const Frame frame = camera->capture(milliseconds(2000));
  EXPECT_THAT(state->calls, ElementsAre("wait 2000", "queue 0"));
  const std::int32_t applied = fakes::fake_applied_exposure(state->cameras[0], 20000);
  EXPECT_EQ(applied, 19992);  // whole lines of 14 us
  EXPECT_EQ(frame.metadata.exposure_us, applied);
  EXPECT_EQ(frame.metadata.gain, 2.0);
  EXPECT_EQ(frame.metadata.sequence, 0U);
  // Stamped at the readout's start: the exposure began `applied` earlier.
  EXPECT_EQ(frame.metadata.timestamp, state->first_frame - microseconds(applied));
  ASSERT_EQ(frame.image.type(), CV_16UC1);
  ASSERT_EQ(frame.image.size(), cv::Size(146, 109));
  const long code = std::lround(0.25 * applied / 20000.0 * 2.0 * 1023.0);
  const auto expected = static_cast<std::uint16_t>(std::lround(code * 65535.0 / 1023.0));
  EXPECT_EQ(frame.image.at<std::uint16_t>(50, 70), expected);
  EXPECT_EQ(frame.image.at<std::uint16_t>(0, 0), 65535);
  EXPECT_EQ(frame.image.at<std::uint16_t>(0, 1), 0);
  EXPECT_EQ(frame.metadata.saturated_pixels, 1);
}

TEST_F(LibcameraCameraTest, FramesWhoseMetadataShowsOldSettingsAreDropped) {
  state->cameras = {fakes::fake_mono_sensor()};
  state->cameras[0].delay_frames = 2;
  auto camera = streaming(20000.0, 2.0);
  const Frame frame = camera->capture(milliseconds(1000));
  EXPECT_THAT(state->calls,
              ElementsAre("wait 1000", "queue 0", "wait 1000", "queue 1", "wait 1000", "queue 2"));
  EXPECT_EQ(frame.metadata.sequence, 2U);
  EXPECT_EQ(frame.metadata.exposure_us, 19992);
  const Frame next = camera->capture(milliseconds(1000));
  EXPECT_EQ(next.metadata.sequence, 3U);
}

TEST_F(LibcameraCameraTest, GainQuantisationWithinToleranceIsAccepted) {
  state->cameras = {fakes::fake_mono_sensor()};
  state->cameras[0].gain_step = 0.1;  // 2.55 is applied as 2.5: 2% off
  auto camera = streaming(20000.0, 2.55);
  const Frame frame = camera->capture(milliseconds(1000));
  EXPECT_NEAR(frame.metadata.gain, 2.5, 1e-6);
  EXPECT_THAT(state->calls, ElementsAre("wait 1000", "queue 0"));
}

TEST_F(LibcameraCameraTest, ShortExposuresMayBeOffByAboutOneLine) {
  state->cameras = {fakes::fake_mono_sensor()};
  state->cameras[0].line_time_us = 45.0;  // 200 us is applied as 4 lines: 180 us, 10% short
  auto camera = streaming(200.0, 1.0);
  const Frame frame = camera->capture(milliseconds(1000));
  EXPECT_EQ(frame.metadata.exposure_us, 180.0);
  EXPECT_THAT(state->calls, ElementsAre("wait 1000", "queue 0"));
}

TEST_F(LibcameraCameraTest, AnExposureOffByMoreThanTheToleranceIsNotSettled) {
  state->cameras = {fakes::fake_mono_sensor()};
  state->cameras[0].line_time_us = 1500.0;  // 20000 us is applied as 19500 us: 2.5% short
  state->cameras[0].delay_frames = 0;
  auto camera = streaming(20000.0, 1.0);
  const HardwareFault fault = fault_of([&] { camera->capture(milliseconds(1000)); });
  EXPECT_EQ(fault.code(), FaultCode::ReadBackMismatch);
  EXPECT_THAT(fault.what(), HasSubstr("exposure of 19500 us"));
}

TEST_F(LibcameraCameraTest, EveryRequeuedRequestCarriesTheSameFixedControls) {
  state->cameras = {fakes::fake_mono_sensor()};
  state->cameras[0].delay_frames = 3;
  auto camera = streaming(15000.0, 4.0);
  camera->capture(milliseconds(1000));
  camera->capture(milliseconds(1000));
  ASSERT_EQ(state->queued_controls.size(), 4U + 5U);
  for (const RequestControls& controls : state->queued_controls) {
    EXPECT_FALSE(controls.ae_enable);
    EXPECT_EQ(controls.exposure_time_us, 15000);
    EXPECT_EQ(controls.analogue_gain, 4.0F);
  }
}

TEST_F(LibcameraCameraTest, SettingsThatNeverShowAreAReadBackMismatchAndCloseTheCamera) {
  state->cameras = {fakes::fake_mono_sensor()};
  state->cameras[0].ignores_controls = true;
  auto camera = streaming(20000.0, 2.0);
  const HardwareFault fault = fault_of([&] { camera->capture(milliseconds(1000)); });
  EXPECT_EQ(fault.code(), FaultCode::ReadBackMismatch);
  EXPECT_THAT(fault.what(), HasSubstr("still applies an exposure of 33000 us at gain 1"));
  EXPECT_THAT(fault.what(), HasSubstr("after 9 frames, not the 20000 us at gain 2"));
  EXPECT_EQ(std::count(state->calls.begin(), state->calls.end(), "wait 1000"), 9);
  EXPECT_THAT(calls_from(state->calls.size() - 2), ElementsAre("stop", "release"));
  EXPECT_TRUE(state->busy.empty());
  const HardwareFault again = fault_of([&] { camera->capture(milliseconds(1000)); });
  EXPECT_EQ(again.code(), FaultCode::IoError);
  EXPECT_THAT(again.what(), HasSubstr("closed after an earlier fault"));
}

TEST_F(LibcameraCameraTest, NoFrameWithinTheTimeoutIsAFrameTimeout) {
  state->cameras = {fakes::fake_mono_sensor()};
  state->script = {FakeLibcameraEvent::Timeout};
  auto camera = streaming();
  const HardwareFault fault = fault_of([&] { camera->capture(milliseconds(500)); });
  EXPECT_EQ(fault.code(), FaultCode::FrameTimeout);
  EXPECT_THAT(fault.what(), HasSubstr("no frame from libcamera camera"));
  EXPECT_THAT(fault.what(), HasSubstr("within 500 ms"));
  EXPECT_THAT(state->calls, ElementsAre("wait 500", "stop", "release"));
}

TEST_F(LibcameraCameraTest, ACameraUnpluggedMidSessionIsDeviceGone) {
  state->cameras = {fakes::fake_mono_sensor()};
  state->script = {FakeLibcameraEvent::Normal, FakeLibcameraEvent::Disconnect};
  auto camera = streaming();
  camera->capture(milliseconds(1000));
  const HardwareFault fault = fault_of([&] { camera->capture(milliseconds(1000)); });
  EXPECT_EQ(fault.code(), FaultCode::DeviceGone);
  EXPECT_THAT(fault.what(), HasSubstr("disconnected"));
  EXPECT_THAT(state->calls, ElementsAre("wait 1000", "queue 0", "wait 1000", "stop", "release"));
}

TEST_F(LibcameraCameraTest, BrokenBuffersAreRequeuedAndSkipped) {
  state->cameras = {fakes::fake_mono_sensor()};
  state->script = {FakeLibcameraEvent::BufferError};
  auto camera = streaming();
  const Frame frame = camera->capture(milliseconds(1000));
  EXPECT_EQ(frame.metadata.sequence, 1U);
  EXPECT_THAT(state->calls, ElementsAre("wait 1000", "queue 0", "wait 1000", "queue 1"));
}

TEST_F(LibcameraCameraTest, BrokenBuffersInARowAreAFrameDropped) {
  state->cameras = {fakes::fake_mono_sensor()};
  state->script.assign(20, FakeLibcameraEvent::BufferError);
  auto camera = streaming();
  const HardwareFault fault = fault_of([&] { camera->capture(milliseconds(1000)); });
  EXPECT_EQ(fault.code(), FaultCode::FrameDropped);
  EXPECT_THAT(fault.what(), HasSubstr("9 failed or cancelled frames in a row"));
  EXPECT_EQ(state->calls.back(), "release");
}

TEST_F(LibcameraCameraTest, MetadataWithoutExposureCannotBeVerified) {
  state->cameras = {fakes::fake_mono_sensor()};
  state->script = {FakeLibcameraEvent::NoExposureMetadata};
  auto camera = streaming();
  const HardwareFault fault = fault_of([&] { camera->capture(milliseconds(1000)); });
  EXPECT_EQ(fault.code(), FaultCode::Unsupported);
  EXPECT_THAT(fault.what(), HasSubstr("cannot be verified"));
}

TEST_F(LibcameraCameraTest, AShortBufferIsAnIoError) {
  state->cameras = {fakes::fake_mono_sensor()};
  state->script = {FakeLibcameraEvent::ShortBuffer};
  auto camera = streaming();
  const HardwareFault fault = fault_of([&] { camera->capture(milliseconds(1000)); });
  EXPECT_EQ(fault.code(), FaultCode::IoError);
  EXPECT_THAT(fault.what(), HasSubstr("short buffer"));
  EXPECT_THAT(calls_from(state->calls.size() - 2), ElementsAre("stop", "release"));
}

TEST_F(LibcameraCameraTest, WithoutASensorTimestampTheStartIsBoundedByTheCompletion) {
  state->cameras = {fakes::fake_mono_sensor()};
  state->script = {FakeLibcameraEvent::NoTimestamp, FakeLibcameraEvent::TimestampFromOtherClock};
  auto camera = streaming();
  const Frame first = camera->capture(milliseconds(1000));
  // completed_at - exposure - one frame time: never later than the true start.
  const auto completed = state->first_frame + state->latency;
  EXPECT_EQ(first.metadata.timestamp, completed - microseconds(19992) - state->frame_time);
  const Frame second = camera->capture(milliseconds(1000));
  const auto completed2 = state->first_frame + state->frame_time + state->latency;
  EXPECT_EQ(second.metadata.timestamp, completed2 - microseconds(19992) - state->frame_time);
}

TEST_F(LibcameraCameraTest, TheLumaOfALimitedRangeStreamIsStretchedToFullScale) {
  state->cameras = {fakes::fake_colour_sensor()};
  state->cameras[0].full_range = false;
  auto camera = streaming(20000.0, 1.0);
  const Frame frame = camera->capture(milliseconds(1000));
  const long code = std::lround(16 + 0.25 * 219);
  EXPECT_EQ(frame.image.at<std::uint16_t>(10, 10), std::lround((code - 16) / 219.0 * 65535.0));
  EXPECT_EQ(frame.image.at<std::uint16_t>(0, 0), 65535);
  EXPECT_EQ(frame.image.at<std::uint16_t>(0, 1), 0);
}

TEST_F(LibcameraCameraTest, DestructionStopsAndReleasesTheCamera) {
  state->cameras = {fakes::fake_mono_sensor()};
  {
    auto camera = streaming();
    camera->capture(milliseconds(1000));
  }
  EXPECT_THAT(calls_from(state->calls.size() - 2), ElementsAre("stop", "release"));
  EXPECT_TRUE(state->busy.empty());
}

TEST_F(LibcameraCameraTest, ReopeningReleasesTheCameraFirst) {
  state->cameras = {fakes::fake_mono_sensor()};
  auto camera = streaming();
  camera->open();
  EXPECT_THAT(state->calls, ElementsAre("stop", "release", "camera_ids",
                                        "acquire " + state->cameras[0].id, "controls"));
}

TEST_F(LibcameraCameraTest, MisuseIsAProgrammingError) {
  state->cameras = {fakes::fake_mono_sensor()};
  auto camera = make();
  EXPECT_THROW(camera->configure(settings_of(20000.0, 1.0)), std::logic_error);
  camera->open();
  EXPECT_THROW(camera->capture(milliseconds(10)), std::logic_error);
}

// grab_settled over this camera: frames begun before the lamp settled are
// dropped by their timestamps, the same as for every backend.
TEST_F(LibcameraCameraTest, GrabSettledDropsFramesBegunBeforeTheLampSettled) {
  state->cameras = {fakes::fake_mono_sensor()};
  auto camera = streaming(20000.0, 2.0);
  GrabRequest request;
  // Frame n's exposure starts at first_frame + n * 50 ms - 19.992 ms.
  request.not_before = state->first_frame + milliseconds(100);
  request.frames_to_average = 2;
  const GrabbedImage image = grab_settled(*camera, request);
  EXPECT_EQ(image.frames_dropped, 3);  // frames 0, 1 and 2 began too early
  EXPECT_EQ(image.frames_averaged, 2);
  EXPECT_EQ(image.frame.metadata.sequence, 4U);
}

}  // namespace
}  // namespace horizon::drivers
