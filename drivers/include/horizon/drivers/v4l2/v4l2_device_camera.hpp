#pragma once

// The V4L2 camera: a UVC or industrial camera through raw ioctls on a
// V4l2Syscalls seam (the factory in v4l2_camera.hpp passes the real calls).
//
// open():      open(O_RDWR | O_NONBLOCK), QUERYCAP, ENUM_FMT.
// configure(): G_FMT, S_FMT; exposure, gain and white balance locked (see
//              drivers/src/v4l2/controls.hpp); REQBUFS, QUERYBUF + mmap, QBUF,
//              STREAMON. A size the driver adjusts is accepted and reported by
//              describe() and settings(); a refused pixel format is an error.
// capture():   poll, DQBUF, convert to CV_16UC1, QBUF.

#include <linux/videodev2.h>

#include <chrono>
#include <memory>
#include <string>

#include "horizon/drivers/camera.hpp"
#include "horizon/drivers/v4l2/pixel_formats.hpp"
#include "horizon/drivers/v4l2/syscalls.hpp"

namespace horizon::drivers::v4l2 {

inline constexpr int kDefaultBufferCount = 4;

enum class TimestampSource;  // drivers/src/v4l2/timestamp.hpp

class V4l2Camera final : public Camera {
 public:
  V4l2Camera(std::shared_ptr<V4l2Syscalls> calls, std::string device_path,
             int buffer_count = kDefaultBufferCount);
  ~V4l2Camera() override;
  V4l2Camera(const V4l2Camera&) = delete;
  V4l2Camera& operator=(const V4l2Camera&) = delete;

  void open() override;
  void configure(const CameraSettings& settings) override;
  CameraSettings settings() const override;  // what the device actually applied
  Frame capture(std::chrono::milliseconds timeout) override;
  std::string describe() const override;

 private:
  struct State;
  GreyImage convert(const v4l2_buffer& buffer) const;  // FrameDropped when unusable
  void note_timestamp_source(TimestampSource source);  // warns once of a fallback
  std::shared_ptr<V4l2Syscalls> calls_;
  std::string path_;
  int buffer_count_;
  std::unique_ptr<State> state_;
};

}  // namespace horizon::drivers::v4l2
