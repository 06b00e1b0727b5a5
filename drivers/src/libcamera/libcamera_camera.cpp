// Placeholder until the libcamera camera backend lands (issue 6); replaced by it.
#include "horizon/drivers/libcamera_camera.hpp"

#include "horizon/drivers/hardware_fault.hpp"

namespace horizon::drivers {

std::unique_ptr<Camera> make_libcamera_camera(const config::CameraConfig& /*camera*/) {
  throw HardwareFault(FaultCode::Unsupported, "the libcamera camera backend is not built yet");
}

}  // namespace horizon::drivers
