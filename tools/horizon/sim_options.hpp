#pragma once

// The simulated-bench options `horizon synth` and `horizon eval` share:
// --scene, --size, --noise, --seed, --config, mapped onto the sim rig.

#include <CLI/CLI.hpp>
#include <cstdint>
#include <optional>
#include <string>

#include "horizon/config/rig_config.hpp"
#include "horizon/drivers/sim_rig.hpp"

namespace horizon::cli {

struct SimRigOptions {
  std::string scene;  // empty: the rig's (small-objects by default)
  std::string size;   // WxH; empty: the rig's
  std::string noise;  // none | realistic; empty: the rig's
  std::optional<std::uint64_t> seed;
  std::string config;  // empty: the standard sim rig
  std::string rig;     // "standard" | "dome" (config/rig.sim-dome.json); empty: standard
};

// Registers the options on a subcommand; `options` must outlive the parse.
// `noise_default` is what --help says an absent --noise means.
void add_sim_rig_options(CLI::App& command, SimRigOptions& options,
                         const std::string& noise_default = "the rig's");

// The rig config the options name (--config, --rig; the standard sim rig by default).
config::RigConfig sim_rig_config(const SimRigOptions& options);

drivers::SimRig sim_rig_of(const config::RigConfig& config, const SimRigOptions& options);

// Warns on stderr when the scene does not fit the camera's view.
void warn_if_scene_too_large(const drivers::SimRig& rig, const char* command);

}  // namespace horizon::cli
