#pragma once

// A fake libcamera behind the StillCameraPort seam. It emulates what the
// LibcameraCamera logic depends on: the camera list, acquisition by one user,
// the offers of the Raw and StillCapture roles, validate() adjusting sizes and
// formats, sensors that quantise exposure to lines and gain to register steps,
// a pipeline delay before new controls show in the metadata, stalls, broken
// buffers and unplugging. Every call is logged for the tests to assert.

#include <chrono>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "horizon/drivers/libcamera/still_camera_port.hpp"

namespace horizon::drivers::fakes {

struct FakeLibcameraSensor {
  std::string id = "/base/soc/i2c0mux/i2c@1/imx296@1a";
  std::optional<StreamOffer> raw;          // nullopt: the role is not offered
  std::optional<StreamOffer> still;        // nullopt: the role is not offered
  std::vector<std::pair<int, int>> sizes;  // sizes validate() keeps; others snap to the first
  CameraControlSupport controls;
  bool full_range = true;
  double line_time_us = 14.0;           // exposure is applied in whole lines, rounded down
  double gain_step = 1.0 / 16.0;        // analogue gain in steps of this size, rounded down
  int delay_frames = 0;                 // frames after start() that still show the defaults
  bool ignores_controls = false;        // never applies what it is asked
  std::set<StreamRole> rejected_roles;  // validate() says Invalid for these
  std::string forced_format;            // validate() changes every format to this one
  std::int32_t default_exposure_us = 33000;
  float default_gain = 1.0F;
  double level = 0.25;  // scene level at 20000 us and gain 1, of full scale
};

// One scripted event, consumed by the next wait_completed().
enum class FakeLibcameraEvent {
  Normal,
  Timeout,
  Disconnect,
  BufferError,
  NoExposureMetadata,
  NoTimestamp,
  TimestampFromOtherClock,
  ShortBuffer,
};

struct FakeLibcameraState {
  std::vector<FakeLibcameraSensor> cameras;
  bool manager_fails = false;
  std::set<std::string> busy;  // ids another program holds
  std::deque<FakeLibcameraEvent> script;

  std::vector<std::string> calls;
  std::vector<RequestControls> queued_controls;  // every request queued, in order
  std::optional<RequestControls> start_controls;
  AppliedStream applied;

  // The fake clock: frame n's readout starts at first_frame + n * frame_time
  // (where the Raspberry Pi pipeline stamps SensorTimestamp) and completes
  // `latency` later.
  std::chrono::steady_clock::time_point first_frame =
      std::chrono::steady_clock::time_point(std::chrono::seconds(1000));
  std::chrono::microseconds frame_time{50000};
  std::chrono::microseconds latency{30000};
};

// A port over `state`, which the test keeps to script it and read its log.
std::unique_ptr<StillCameraPort> make_fake_port(std::shared_ptr<FakeLibcameraState> state);

// What the sensor applies when asked for `exposure_us` and `gain`.
std::int32_t fake_applied_exposure(const FakeLibcameraSensor& sensor, std::int32_t exposure_us);
float fake_applied_gain(const FakeLibcameraSensor& sensor, float gain);

// Offers that real cameras make: a mono global-shutter sensor on a Raspberry Pi
// (Raw mono formats and YUV), and a colour one (Bayer raw and YUV), with their
// sizes divided by ten to keep the tests fast.
FakeLibcameraSensor fake_mono_sensor();
FakeLibcameraSensor fake_colour_sensor();

}  // namespace horizon::drivers::fakes
