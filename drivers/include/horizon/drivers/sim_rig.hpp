#pragma once

// The one mapping from a rig config onto the simulated bench's own parameters
// (docs/sim.md, "Mapping the rig config"). The daemon's sim backends and
// `horizon synth` both use it, so a capture through the daemon and a synthetic
// session of the same rig and seed get the same images.

#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "horizon/config/rig_config.hpp"
#include "horizon/sim/bench.hpp"
#include "horizon/sim/sim_camera.hpp"
#include "horizon/sim/sim_relay_bank.hpp"

namespace horizon::drivers {

// The bulbs of a rig differ the same way whatever the noise seed.
inline constexpr std::uint64_t kSimImbalanceSeed = 7;

// What a command line may change on top of the config.
struct SimRigOverrides {
  std::optional<std::string> scene;  // preset name or scene JSON file
  std::optional<cv::Size> size;
  std::optional<config::NoiseLevel> noise;
  std::optional<std::uint64_t> seed;
};

struct SimRig {
  sim::BenchParams bench;
  sim::SimCameraParams camera;
  sim::SimRelayParams relays;
  sim::Exposure exposure;
};

// Throws std::invalid_argument when the rig's camera is not the sim backend, and
// what load_scene throws for an unknown scene. With noise None the bench is
// ideal, the paper's model: no sensor noise (16 bit), balanced bulbs, only
// direct light (no stray light, no interreflection).
SimRig sim_rig_from_config(const config::RigConfig& rig, const SimRigOverrides& overrides = {});

// The sim relay bank of a rig: its channels, the lamp each one switches and
// the state file standing in for the hardware.
sim::SimRelayParams sim_relay_params(const config::RigConfig& rig);

// The sim backends of a rig, wired together: the relays light the bench's lamps,
// the camera looks at the bench, the test (or the operator prompts) place targets.
struct SimBackends {
  std::shared_ptr<sim::SimBench> bench;
  std::unique_ptr<sim::SimRelayBank> relays;
  std::unique_ptr<sim::SimCamera> camera;
};

SimBackends make_sim_backends(const config::RigConfig& rig, const SimRigOverrides& overrides = {});

// The standard simulated rig (lamps of DESIGN.md, the config's sim defaults).
config::RigConfig default_sim_rig_config();

}  // namespace horizon::drivers
