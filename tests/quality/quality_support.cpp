#include "quality_support.hpp"

#include "horizon/drivers/sim_rig.hpp"

namespace horizon::quality {

tools::SyntheticCapture capture(const std::string& scene, config::NoiseLevel noise, cv::Size size,
                                std::uint64_t seed) {
  drivers::SimRigOverrides overrides;
  overrides.scene = scene;
  overrides.size = size;
  overrides.noise = noise;
  overrides.seed = seed;
  return tools::synthesize(drivers::default_sim_rig_config(), overrides);
}

}  // namespace horizon::quality
