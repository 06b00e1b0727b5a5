// Placeholder until the V4L2 camera backend lands (issue 6); replaced by it.
#include "horizon/drivers/v4l2_camera.hpp"

#include "horizon/drivers/hardware_fault.hpp"

namespace horizon::drivers {

std::unique_ptr<Camera> make_v4l2_camera(const config::CameraConfig& /*camera*/) {
  throw HardwareFault(FaultCode::Unsupported, "the V4L2 camera backend is not built yet");
}

}  // namespace horizon::drivers
