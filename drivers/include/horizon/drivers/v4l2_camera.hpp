#pragma once

// UVC and industrial cameras through raw V4L2 ioctls (no libv4l2 conversions).

#include <memory>

#include "horizon/config/rig_config.hpp"
#include "horizon/drivers/camera.hpp"

namespace horizon::drivers {

// `camera.params` must hold a V4l2Camera. The camera is not opened yet.
std::unique_ptr<Camera> make_v4l2_camera(const config::CameraConfig& camera);

}  // namespace horizon::drivers
