#pragma once

// Raspberry Pi cameras through libcamera (0.0.3 on bookworm, newer on Pi OS).

#include <memory>

#include "horizon/config/rig_config.hpp"
#include "horizon/drivers/camera.hpp"

namespace horizon::drivers {

// `camera.params` must hold a LibcameraCamera. The camera is not opened yet.
std::unique_ptr<Camera> make_libcamera_camera(const config::CameraConfig& camera);

}  // namespace horizon::drivers
