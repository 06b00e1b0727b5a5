#include "horizon/drivers/libcamera_camera.hpp"

#include <stdexcept>

#include "horizon/drivers/libcamera/libcamera_still_camera.hpp"
#include "horizon/drivers/libcamera/still_camera_port.hpp"

namespace horizon::drivers {

std::unique_ptr<Camera> make_libcamera_camera(const config::CameraConfig& camera) {
  const auto* params = std::get_if<config::LibcameraCamera>(&camera.params);
  if (params == nullptr) {
    throw std::invalid_argument("make_libcamera_camera needs a camera.libcamera block");
  }
  return std::make_unique<LibcameraCamera>(*params, make_libcamera_still_camera_port());
}

}  // namespace horizon::drivers
