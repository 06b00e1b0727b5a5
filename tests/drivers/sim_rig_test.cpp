// The rig config -> simulated bench mapping shared by the daemon and `horizon synth`.

#include "horizon/drivers/sim_rig.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "horizon/config/load.hpp"

namespace horizon::drivers {
namespace {

config::RigConfig sim_rig_json() {
  std::ifstream file(std::string(HORIZON_SOURCE_DIR) + "/config/rig.sim.json");
  std::stringstream text;
  text << file.rdbuf();
  return config::parse_rig_config(text.str(), "rig.sim.json");
}

TEST(SimRig, MapsTheSimBlocksOfTheConfig) {
  const SimRig rig = sim_rig_from_config(sim_rig_json());
  EXPECT_EQ(rig.bench.render.camera.width, 1600);
  EXPECT_EQ(rig.bench.render.camera.height_mm, 600.0);
  EXPECT_EQ(rig.bench.scene.name, "small-objects");
  ASSERT_EQ(rig.bench.render.lamps.size(), 8U);
  EXPECT_EQ(rig.bench.render.lamps[1].name, "NE");
  EXPECT_EQ(rig.bench.render.lamps[1].position_mm, cv::Vec3d(350.0, 350.0, 495.0));
  double spread = 0.0;
  for (const sim::SimLamp& lamp : rig.bench.render.lamps) {
    EXPECT_NEAR(lamp.intensity, 1.0, 0.1);
    spread = std::max(spread, std::abs(lamp.intensity - 1.0));
  }
  EXPECT_GT(spread, 0.01) << "realistic bulbs are unbalanced";
  EXPECT_EQ(rig.bench.render.optics.stray_light, 0.02);
  EXPECT_EQ(rig.bench.render.optics.interreflection, 1.0);
  EXPECT_EQ(rig.camera.sensor.bit_depth, 12);
  EXPECT_TRUE(rig.camera.sensor.shot_noise);
  EXPECT_EQ(rig.camera.latency, std::chrono::milliseconds(30));
  EXPECT_EQ(rig.relays.channels, 8);
  EXPECT_EQ(rig.relays.lamp_of_channel[5], 5);
  EXPECT_EQ(rig.relays.state_file, "/tmp/horizond-sim/relays.state");
  EXPECT_EQ(rig.exposure.exposure_us, 20000.0);
}

TEST(SimRig, NoNoiseMeansAnIdealBench) {
  SimRigOverrides overrides;
  overrides.noise = config::NoiseLevel::None;
  overrides.size = cv::Size(320, 240);
  overrides.scene = "grooves";
  overrides.seed = 9;
  const SimRig rig = sim_rig_from_config(sim_rig_json(), overrides);
  for (const sim::SimLamp& lamp : rig.bench.render.lamps) {
    EXPECT_EQ(lamp.intensity, 1.0);
  }
  EXPECT_EQ(rig.bench.render.optics.stray_light, 0.0);
  EXPECT_EQ(rig.bench.render.optics.interreflection, 0.0);
  EXPECT_EQ(rig.camera.sensor.bit_depth, 16);
  EXPECT_FALSE(rig.camera.sensor.shot_noise);
  EXPECT_EQ(rig.bench.render.camera.width, 320);
  EXPECT_EQ(rig.bench.scene.name, "grooves");
  EXPECT_EQ(rig.camera.seed, 9U);
}

TEST(SimRig, RelayWiringFollowsTheLampsChannels) {
  config::RigConfig config = sim_rig_json();
  std::swap(config.lamps[0].relay_channel, config.lamps[7].relay_channel);
  const SimRig rig = sim_rig_from_config(config);
  EXPECT_EQ(rig.relays.lamp_of_channel[0], 7);
  EXPECT_EQ(rig.relays.lamp_of_channel[7], 0);
}

TEST(SimRig, BackendsAreWiredTogether) {
  config::RigConfig config = default_sim_rig_config();
  SimRigOverrides overrides;
  overrides.size = cv::Size(160, 120);
  overrides.noise = config::NoiseLevel::None;
  SimBackends sim = make_sim_backends(config, overrides);
  sim.camera->open();
  sim.bench->place(sim::Target::WhiteReference);
  const double dark = cv::mean(sim.camera->capture(std::chrono::seconds(1)).image)[0];
  sim.relays->set(3, true);
  EXPECT_TRUE(sim.bench->lamps_lit()[3]);
  const double lit = cv::mean(sim.camera->capture(std::chrono::seconds(1)).image)[0];
  EXPECT_LT(dark, 1.0);
  EXPECT_GT(lit, 0.25 * 65535);
  EXPECT_EQ(sim.relays->describe(), "sim relay bank (8 channels)");
}

TEST(SimRig, RefusesARealCamera) {
  config::RigConfig config = default_sim_rig_config();
  config.camera.backend = "v4l2";
  config.camera.params = config::V4l2Camera{};
  EXPECT_THROW(sim_rig_from_config(config), std::invalid_argument);
}

}  // namespace
}  // namespace horizon::drivers
