#pragma once

#include <chrono>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>

namespace horizon::drivers {

struct CameraSettings {
  double exposure_us = 20000.0;
  double gain = 1.0;
  int width = 0;  // 0: the backend's default
  int height = 0;
  std::string pixel_format;  // FourCC such as "YUYV", "GREY", "Y16 "; empty: the backend's choice
};

struct FrameMetadata {
  std::chrono::steady_clock::time_point timestamp;  // start of exposure where known
  double exposure_us = 0.0;                         // exposure actually applied
  double gain = 1.0;                                // gain actually applied
  int saturated_pixels = 0;
  std::uint64_t sequence = 0;
};

// A frame as the camera delivers it: CV_16UC1, values scaled so 65535 is the
// sensor's full scale, camera response not yet undone (the session records it).
struct Frame {
  cv::Mat image;
  FrameMetadata metadata;
};

// Implementations throw HardwareFault when the device fails. capture() returns
// the next frame the device delivers, stamped with the start of its exposure;
// dropping frames that show an old lamp state and averaging are done above it
// (frame_grabber.hpp), the same for every backend.
class Camera {
 public:
  virtual ~Camera() = default;

  virtual void open() = 0;
  virtual void configure(const CameraSettings& settings) = 0;
  virtual CameraSettings settings() const = 0;
  virtual Frame capture(std::chrono::milliseconds timeout) = 0;
  virtual std::string describe() const = 0;
};

}  // namespace horizon::drivers
