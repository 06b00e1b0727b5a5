// The real libcamera backend on a machine without a camera (CI, the dev
// container): the factory builds it, and open() fails at once with
// DeviceNotFound and a sentence a technician can act on, whether libcamera's
// camera manager starts with no camera or cannot start at all.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "horizon/drivers/hardware_fault.hpp"
#include "horizon/drivers/libcamera_camera.hpp"

namespace horizon::drivers {
namespace {

using ::testing::HasSubstr;

config::CameraConfig libcamera_config(std::string camera_id = "") {
  config::CameraConfig config;
  config.backend = "libcamera";
  config::LibcameraCamera params;
  params.camera_id = std::move(camera_id);
  config.params = params;
  return config;
}

// Opens `camera`; a machine that has a camera skips, loudly.
HardwareFault open_fault(Camera& camera) {
  try {
    camera.open();
  } catch (const HardwareFault& fault) {
    return fault;
  }
  return HardwareFault(FaultCode::IoError, "opened");
}

TEST(LibcameraFactory, OpeningWithoutACameraIsDeviceNotFound) {
  const std::unique_ptr<Camera> camera = make_libcamera_camera(libcamera_config());
  EXPECT_EQ(camera->describe(), "libcamera camera (not open)");
  const HardwareFault fault = open_fault(*camera);
  if (std::string(fault.what()) == "opened") {
    GTEST_SKIP() << "this machine has a libcamera camera: " << camera->describe();
  }
  EXPECT_EQ(fault.code(), FaultCode::DeviceNotFound);
  EXPECT_THAT(fault.what(), HasSubstr("no camera found by libcamera"));
  EXPECT_THAT(fault.what(), HasSubstr("check"));
}

TEST(LibcameraFactory, CamerasShareTheOneCameraManagerOfTheProcess) {
  // libcamera aborts on a second CameraManager: two cameras, opened while both
  // are alive, and again, must share one.
  const std::unique_ptr<Camera> first = make_libcamera_camera(libcamera_config());
  const std::unique_ptr<Camera> second = make_libcamera_camera(libcamera_config("imx708"));
  for (int attempt = 0; attempt < 2; ++attempt) {
    const HardwareFault a = open_fault(*first);
    const HardwareFault b = open_fault(*second);
    if (std::string(a.what()) == "opened") {
      GTEST_SKIP() << "this machine has a libcamera camera";
    }
    EXPECT_EQ(a.code(), FaultCode::DeviceNotFound);
    EXPECT_EQ(b.code(), FaultCode::DeviceNotFound);
  }
}

TEST(LibcameraFactory, AConfigWithoutALibcameraBlockIsAProgrammingError) {
  config::CameraConfig config;
  config.backend = "libcamera";
  config.params = config::V4l2Camera{};
  EXPECT_THROW(make_libcamera_camera(config), std::invalid_argument);
}

}  // namespace
}  // namespace horizon::drivers
