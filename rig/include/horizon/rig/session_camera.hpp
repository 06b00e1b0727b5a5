#pragma once

#include "horizon/config/rig_config.hpp"
#include "horizon/pipeline/io/session.hpp"

namespace horizon::rig {

inline pipeline::Response session_response_of(config::ResponseKind kind) {
  switch (kind) {
    case config::ResponseKind::Srgb:
      return pipeline::Response::Srgb;
    case config::ResponseKind::Gamma:
      return pipeline::Response::Gamma;
    case config::ResponseKind::Linear:
      break;
  }
  return pipeline::Response::Linear;
}

// The session's camera record for frames taken with `camera`'s response and
// black level at the given exposure and gain (the sim's exposure may differ
// from the config's: it is whatever the bench was set to).
inline pipeline::SessionCamera session_camera_of(const config::CameraConfig& camera,
                                                 double exposure_us, double gain) {
  return {{session_response_of(camera.response.kind), camera.response.gamma},
          camera.black_level,
          exposure_us,
          gain};
}

}  // namespace horizon::rig
