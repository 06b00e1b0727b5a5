// The factory the registry calls: the V4L2 camera on the real system calls.
#include "horizon/drivers/v4l2_camera.hpp"

#include <stdexcept>

#include "horizon/drivers/v4l2/v4l2_device_camera.hpp"

namespace horizon::drivers {

std::unique_ptr<Camera> make_v4l2_camera(const config::CameraConfig& camera) {
  const auto* params = std::get_if<config::V4l2Camera>(&camera.params);
  if (params == nullptr) {
    throw std::invalid_argument("make_v4l2_camera: camera.params holds no v4l2 block");
  }
  return std::make_unique<v4l2::V4l2Camera>(v4l2::system_v4l2_syscalls(), params->device);
}

}  // namespace horizon::drivers
