// The rig config as the sequencer uses it: its settings, and the session
// manifest a capture starts from.

#include <cmath>

#include "horizon/rig/session_camera.hpp"
#include "sequencer_job.hpp"

namespace horizon::daemon {

SequencerSettings sequencer_settings(const config::RigConfig& rig) {
  const config::CaptureConfig& capture = rig.capture;
  SequencerSettings settings;
  settings.capture = lamp_capture_settings(rig);
  settings.capture.frame_retries = capture.frame_retries;
  settings.capture.max_saturated_fraction = capture.max_saturated_fraction;
  settings.capture.min_light_over_dark = capture.min_light_over_dark;
  settings.prompt_timeout = std::chrono::seconds(capture.prompt_timeout_s);
  settings.checkerboard_lamp = capture.checkerboard_lamp;
  settings.calibration_warn_age =
      std::chrono::seconds(std::llround(capture.calibration_warn_age_h * 3600.0));
  settings.preview = {capture.preview_azimuth_deg, capture.preview_elevation_deg};
  return settings;
}

pipeline::SessionManifest session_manifest_of(const config::RigConfig& rig) {
  pipeline::SessionManifest manifest;
  for (const std::string& name : standard_lamps(rig)) {
    const auto& p = rig.lamp(name).position_mm;
    manifest.lamps.push_back({name, cv::Vec3d(p[0], p[1], p[2])});
  }
  const config::CameraConfig& camera = rig.camera;
  manifest.camera = rig::session_camera_of(camera, camera.exposure_us, camera.gain);
  const config::CheckerboardConfig& board = rig.capture.checkerboard;
  pipeline::CheckerboardGeometry geometry;
  geometry.inner_cols = board.inner_cols;
  geometry.inner_rows = board.inner_rows;
  geometry.square_mm = board.square_mm;
  manifest.geometry.checkerboard = geometry;
  return manifest;
}

}  // namespace horizon::daemon
