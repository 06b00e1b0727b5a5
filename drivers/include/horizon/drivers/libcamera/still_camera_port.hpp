#pragma once

// The seam between the libcamera camera's logic (LibcameraCamera) and the
// library itself. Only the adapter behind make_libcamera_still_camera_port()
// includes libcamera headers; everything here is plain values, so the logic is
// tested against a fake port that emulates a camera (tests/drivers/fakes/).

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace horizon::drivers {

// libcamera's StreamRole values that this backend uses.
enum class StreamRole { Raw, StillCapture };

const char* stream_role_name(StreamRole role);  // "Raw", "StillCapture"

// What a role offers on the acquired camera (Camera::generateConfiguration).
// Pixel formats are libcamera's names (PixelFormat::toString): "YUV420",
// "NV12", "R8", "R10", "R12", "R16", "R10_CSI2P", "R12_CSI2P", ...
struct StreamOffer {
  std::vector<std::string> pixel_formats;
  std::string default_format;
  int default_width = 0;
  int default_height = 0;
};

struct StreamChoice {
  StreamRole role = StreamRole::StillCapture;
  std::string pixel_format;
  int width = 0;  // 0: the role's default size
  int height = 0;
};

enum class ConfigurationStatus { Valid, Adjusted, Invalid };

// What CameraConfiguration::validate() and Camera::configure() left in force.
struct AppliedStream {
  ConfigurationStatus status = ConfigurationStatus::Invalid;
  std::string pixel_format;
  int width = 0;
  int height = 0;
  int stride = 0;          // bytes per line of the first plane
  int buffer_count = 0;    // request slots 0 .. buffer_count-1
  bool full_range = true;  // YUV: luma spans 0-255 (false: 16-235)
};

struct ControlRange {
  double min = 0.0;
  double max = 0.0;
};

// The controls the acquired camera lists (Camera::controls()).
struct CameraControlSupport {
  std::optional<ControlRange> exposure_time_us;
  std::optional<ControlRange> analogue_gain;
  bool ae_enable = false;
  bool exposure_time_mode = false;  // libcamera 0.5 and later
  bool analogue_gain_mode = false;  // libcamera 0.5 and later
  bool awb_enable = false;
  bool colour_gains = false;
};

// The controls every request carries. The optional ones are set only when the
// camera lists them.
struct RequestControls {
  bool ae_enable = false;
  std::int32_t exposure_time_us = 0;
  float analogue_gain = 1.0F;
  bool set_manual_modes = false;       // ExposureTimeMode/AnalogueGainMode = Manual
  bool set_awb_off = false;            // AwbEnable = false
  bool set_unit_colour_gains = false;  // ColourGains = {1, 1}
};

// A completed request's metadata as plain values (absent when not reported).
struct CompletedMetadata {
  std::optional<std::int64_t> sensor_timestamp_ns;  // CLOCK_MONOTONIC
  std::optional<std::int32_t> exposure_time_us;
  std::optional<float> analogue_gain;
  std::optional<std::int64_t> frame_duration_us;
};

enum class RequestOutcome { Complete, Cancelled, BufferError };

struct CompletedRequest {
  int slot = 0;
  RequestOutcome outcome = RequestOutcome::Complete;
  std::uint64_t sequence = 0;
  // The first plane as the camera wrote it; valid until the slot is queued
  // again, or the port is stopped or released.
  std::span<const std::uint8_t> first_plane;
  CompletedMetadata metadata;
  std::chrono::steady_clock::time_point completed_at;  // when the port saw it
};

// The result of waiting for a request: a request, nothing within the timeout,
// or the camera unplugged (Camera::disconnected).
struct WaitResult {
  enum class Kind { Completed, TimedOut, Disconnected };
  Kind kind = Kind::TimedOut;
  std::optional<CompletedRequest> request;  // set when kind == Completed
};

// Implementations throw HardwareFault for the library's failures, with a
// sentence naming the camera and the cause.
class StillCameraPort {
 public:
  virtual ~StillCameraPort() = default;

  // Starts the camera manager on first use and lists the cameras' ids.
  virtual std::vector<std::string> camera_ids() = 0;
  virtual void acquire(const std::string& id) = 0;
  virtual CameraControlSupport controls() = 0;
  // What `role` offers; nullopt when the camera cannot produce that role.
  virtual std::optional<StreamOffer> offer(StreamRole role) = 0;
  // validate(), configure(), allocate the buffers and map them.
  virtual AppliedStream configure(const StreamChoice& choice) = 0;
  virtual void start(const RequestControls& controls) = 0;
  virtual void queue(int slot, const RequestControls& controls) = 0;
  virtual WaitResult wait_completed(std::chrono::milliseconds timeout) = 0;
  // Stops streaming (pending requests complete as cancelled and are dropped);
  // does nothing when not started.
  virtual void stop() = 0;
  // Frees the buffers and releases the camera; does nothing when not acquired.
  virtual void release() = 0;
};

// The real port over libcamera's CameraManager (one per process, shared).
std::unique_ptr<StillCameraPort> make_libcamera_still_camera_port();

}  // namespace horizon::drivers
