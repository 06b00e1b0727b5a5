// The V4L2 factory on the real system calls, where no camera is needed.

#include <gtest/gtest.h>

#include "horizon/drivers/hardware_fault.hpp"
#include "horizon/drivers/v4l2_camera.hpp"

namespace horizon::drivers {
namespace {

config::CameraConfig v4l2_config(const std::string& device) {
  config::CameraConfig camera;
  camera.backend = "v4l2";
  config::V4l2Camera params;
  params.device = device;
  camera.params = params;
  return camera;
}

HardwareFault open_fault(const std::string& device) {
  const std::unique_ptr<Camera> camera = make_v4l2_camera(v4l2_config(device));
  try {
    camera->open();
  } catch (const HardwareFault& fault) {
    return fault;
  }
  ADD_FAILURE() << "opening " << device << " did not fail";
  return HardwareFault(FaultCode::IoError, "none");
}

TEST(V4l2Factory, AMissingDeviceIsDeviceNotFoundNamingIt) {
  const HardwareFault fault = open_fault("/dev/video-horizon-test-absent");
  EXPECT_EQ(fault.code(), FaultCode::DeviceNotFound);
  EXPECT_NE(std::string(fault.what()).find("no camera at /dev/video-horizon-test-absent"),
            std::string::npos)
      << fault.what();
}

TEST(V4l2Factory, AFileThatIsNoV4l2DeviceIsRefusedAtQuerycap) {
  const HardwareFault fault = open_fault("/dev/null");
  EXPECT_EQ(fault.code(), FaultCode::DeviceNotFound);
  EXPECT_NE(std::string(fault.what()).find("/dev/null is not a V4L2 device"), std::string::npos)
      << fault.what();
}

TEST(V4l2Factory, ACameraConfigWithoutAV4l2BlockIsAProgrammingError) {
  config::CameraConfig camera;
  camera.params = config::SimCamera{};
  EXPECT_THROW(make_v4l2_camera(camera), std::invalid_argument);
}

}  // namespace
}  // namespace horizon::drivers
