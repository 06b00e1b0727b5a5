#pragma once

// Builds a rig's backends by name from its config ("sim", "gpio", "usb-hid",
// "v4l2", "libcamera"), opening every device at once so that a missing one
// stops the start-up with a message naming the device and the config path.

#include <memory>
#include <stdexcept>
#include <string>

#include "horizon/config/rig_config.hpp"
#include "horizon/drivers/camera.hpp"
#include "horizon/drivers/frame_grabber.hpp"
#include "horizon/drivers/hardware_fault.hpp"
#include "horizon/drivers/operator_input.hpp"
#include "horizon/drivers/relay_bank.hpp"
#include "horizon/drivers/sim_rig.hpp"

namespace horizon::drivers {

// A device named in the config could not be opened. what() reads
// "<source>: <json path>: <the backend's own sentence>".
class StartupError : public std::runtime_error {
 public:
  StartupError(std::string source, std::string json_path, const HardwareFault& cause);
  const std::string& json_path() const { return json_path_; }
  FaultCode code() const { return code_; }

 private:
  std::string json_path_;
  FaultCode code_;
};

struct RigBackends {
  std::shared_ptr<sim::SimBench> sim_bench;  // set when the camera is the sim
  std::unique_ptr<RelayBank> relays;
  std::unique_ptr<Camera> camera;                 // opened and configured
  std::unique_ptr<OperatorInput> operator_input;  // null for backend "none"
};

// `source` names the config in messages (usually its file path). The sim
// overrides apply when the camera is the sim backend.
RigBackends open_rig_backends(const config::RigConfig& rig, const std::string& source,
                              const SimRigOverrides& sim_overrides = {});

// Only the relays, for `horizond --all-off`: no camera is opened.
std::unique_ptr<RelayBank> open_relay_bank(const config::RigConfig& rig, const std::string& source);

// The camera settings the config asks for.
CameraSettings camera_settings_of(const config::CameraConfig& camera);

// How the rig takes one image after a lamp change (not_before left unset): its
// frames to average, its V4L2 frames to discard, and a frame timeout that
// allows for the exposure (at least 2 s; 4 exposures + 1 s for long ones).
GrabRequest grab_request_of(const config::RigConfig& rig);

}  // namespace horizon::drivers
