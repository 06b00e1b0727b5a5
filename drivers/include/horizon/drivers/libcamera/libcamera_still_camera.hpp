#pragma once

// The libcamera camera's logic on top of the StillCameraPort seam: choosing the
// camera and the stream, fixing exposure and gain in every request, verifying
// them from each completed request's metadata, timeouts, conversion, and
// stopping and releasing the camera on destruction and after faults.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "horizon/config/rig_config.hpp"
#include "horizon/drivers/camera.hpp"
#include "horizon/drivers/hardware_fault.hpp"
#include "horizon/drivers/libcamera/still_camera_port.hpp"

namespace horizon::drivers {

struct LibcameraVerification {
  // Sensors quantise exposure to whole lines and gain to register steps, so
  // the metadata may differ from the request by this much and still count.
  double exposure_relative = 0.02;
  double exposure_absolute_us = 50.0;  // about one line at the slowest readouts
  double gain_relative = 0.04;
  // Frames whose metadata still shows other settings (pipeline latency) are
  // dropped, at most this many in a row before it is a fault.
  int max_unsettled_frames = 8;
};

class LibcameraCamera final : public Camera {
 public:
  LibcameraCamera(config::LibcameraCamera params, std::unique_ptr<StillCameraPort> port,
                  LibcameraVerification verification = {});
  ~LibcameraCamera() override;
  LibcameraCamera(const LibcameraCamera&) = delete;
  LibcameraCamera& operator=(const LibcameraCamera&) = delete;

  void open() override;
  void configure(const CameraSettings& settings) override;
  CameraSettings settings() const override { return settings_; }
  Frame capture(std::chrono::milliseconds timeout) override;
  std::string describe() const override;

  const std::string& camera_id() const { return camera_id_; }
  const AppliedStream& stream() const { return stream_; }
  const RequestControls& request_controls() const { return controls_; }

 private:
  std::string pick_camera(const std::vector<std::string>& ids) const;
  std::vector<StreamChoice> candidate_streams(const CameraSettings& settings);
  void apply_stream(const std::vector<StreamChoice>& candidates, const CameraSettings& settings);
  RequestControls controls_for(const CameraSettings& settings) const;
  void check_ranges(const CameraSettings& settings) const;
  void start_streaming();
  Frame capture_settled(std::chrono::milliseconds timeout);
  CompletedRequest next_request(std::chrono::milliseconds timeout);
  bool settled(const CompletedMetadata& metadata) const;
  Frame to_frame(const CompletedRequest& request) const;
  void close() noexcept;

  config::LibcameraCamera params_;
  std::unique_ptr<StillCameraPort> port_;
  LibcameraVerification verification_;
  std::string camera_id_;
  CameraControlSupport support_;
  CameraSettings settings_;
  AppliedStream stream_;
  RequestControls controls_;
  bool acquired_ = false;
  bool streaming_ = false;
  std::optional<std::string> closed_by_fault_;
};

}  // namespace horizon::drivers
