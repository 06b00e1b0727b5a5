#include "horizon/drivers/sim_rig.hpp"

#include <cmath>
#include <stdexcept>

namespace horizon::drivers {

namespace {

sim::ResponseCurve curve_of(config::ResponseKind kind) {
  switch (kind) {
    case config::ResponseKind::Srgb:
      return sim::ResponseCurve::Srgb;
    case config::ResponseKind::Gamma:
      return sim::ResponseCurve::Gamma;
    case config::ResponseKind::Linear:
      break;
  }
  return sim::ResponseCurve::Linear;
}

sim::SensorParams sensor_of(const config::CameraConfig& camera, const config::SimCamera& block,
                            bool realistic) {
  sim::SensorParams sensor =
      sim::sensor_preset(realistic ? sim::NoisePreset::Realistic : sim::NoisePreset::None);
  sensor.bit_depth = realistic ? block.bit_depth : 16;
  sensor.response = curve_of(camera.response.kind);
  sensor.gamma = camera.response.gamma;
  sensor.black_level = camera.black_level;
  // A JPEG camera is an 8-bit camera; the ideal bench has neither.
  sensor.jpeg_quality = realistic ? block.jpeg_quality : 0;
  if (sensor.jpeg_quality > 0) {
    sensor.bit_depth = 8;
  }
  return sensor;
}

// Each lamp's reflector aimed at the beam's point, missing it by up to the
// spread (a fixed seed: the same rig is aimed the same way every time).
std::optional<sim::Beam> beam_of(const config::SimCamera& block, cv::RNG& rng) {
  if (!block.lamp_beam) {
    return std::nullopt;
  }
  const config::SimLampBeam& b = *block.lamp_beam;
  const double angle = rng.uniform(0.0, 2.0 * CV_PI);
  const double miss = b.aim_spread_mm * std::sqrt(rng.uniform(0.0, 1.0));
  return sim::Beam{
      b.angle_deg,
      b.edge_deg,
      {b.aim_mm[0] + miss * std::cos(angle), b.aim_mm[1] + miss * std::sin(angle), b.aim_mm[2]}};
}

std::vector<sim::SimLamp> lamps_of(const config::RigConfig& rig, const config::SimCamera& block) {
  std::vector<sim::SimLamp> lamps;
  cv::RNG rng(kSimImbalanceSeed + 1);
  for (const config::Lamp& lamp : rig.lamps) {
    const auto& p = lamp.position_mm;
    lamps.push_back({lamp.name, {p[0], p[1], p[2]}, 1.0, beam_of(block, rng)});
  }
  return lamps;
}

// A scene made for a narrower view (a coin) gets the lens that frames it.
double fov_for(const sim::Scene& scene, const config::SimCamera& block) {
  if (!scene.view_width_mm) {
    return block.fov_deg;
  }
  return 2.0 * std::atan(0.5 * *scene.view_width_mm / block.camera_height_mm) * 180.0 / CV_PI;
}

// ...unless the scene is made for a narrower view than the board fits (a
// coin under a macro lens): a lab calibrates such a view with a board printed
// to fit it, so the board is scaled to two thirds of the view's width, as
// the standard board (300 mm) is of the standard view (437 mm).
void fit_board_to_view(sim::BenchParams& bench) {
  constexpr double kBoardShareOfView = 300.0 / 437.0;
  if (!bench.scene.view_width_mm)
    return;
  sim::CheckerboardTarget& board = bench.checkerboard;
  const double board_mm = (board.inner_cols + 1) * board.square_mm;
  const double fits_mm = kBoardShareOfView * *bench.scene.view_width_mm;
  if (board_mm > fits_mm)
    board.square_mm *= fits_mm / board_mm;
}

}  // namespace

sim::SimRelayParams sim_relay_params(const config::RigConfig& rig) {
  sim::SimRelayParams relays;
  relays.channels = config::relay_channel_count(rig.relays);
  relays.lamp_of_channel.assign(static_cast<std::size_t>(relays.channels), -1);
  for (std::size_t i = 0; i < rig.lamps.size(); ++i) {
    const int channel = rig.lamps[i].relay_channel;
    if (channel >= 0 && channel < relays.channels) {
      relays.lamp_of_channel[static_cast<std::size_t>(channel)] = static_cast<int>(i);
    }
  }
  if (const auto* sim_relays = std::get_if<config::SimRelays>(&rig.relays.params)) {
    relays.state_file = sim_relays->state_file;
  }
  return relays;
}

SimRig sim_rig_from_config(const config::RigConfig& rig, const SimRigOverrides& overrides) {
  const auto* block = std::get_if<config::SimCamera>(&rig.camera.params);
  if (rig.camera.backend != "sim" || block == nullptr) {
    throw std::invalid_argument("the rig's camera is '" + rig.camera.backend + "', not the sim");
  }
  const bool realistic = overrides.noise.value_or(block->noise) == config::NoiseLevel::Realistic;
  const cv::Size size = overrides.size.value_or(cv::Size(block->width, block->height));
  SimRig out;
  out.bench.scene = sim::load_scene(overrides.scene.value_or(block->scene));
  out.bench.render.camera = {size.width, size.height, block->camera_height_mm,
                             fov_for(out.bench.scene, *block)};
  out.bench.render.camera.tilt_deg = {block->tilt_deg[0], block->tilt_deg[1]};
  out.bench.render.lamps = sim::with_imbalance(
      lamps_of(rig, *block), realistic ? block->lamp_imbalance : 0.0, kSimImbalanceSeed);
  out.bench.render.optics.stray_light = realistic ? block->stray_light : 0.0;
  out.bench.render.optics.interreflection = realistic ? 1.0 : 0.0;
  // The board on the sim bench is the one the config says is printed...
  out.bench.checkerboard.inner_cols = rig.capture.checkerboard.inner_cols;
  out.bench.checkerboard.inner_rows = rig.capture.checkerboard.inner_rows;
  out.bench.checkerboard.square_mm = rig.capture.checkerboard.square_mm;
  fit_board_to_view(out.bench);
  out.camera.sensor = sensor_of(rig.camera, *block, realistic);
  out.camera.seed = overrides.seed.value_or(block->seed);
  out.camera.latency = std::chrono::milliseconds(static_cast<long long>(block->latency_ms));
  out.relays = sim_relay_params(rig);
  out.exposure = {rig.camera.exposure_us, rig.camera.gain};
  return out;
}

SimBackends make_sim_backends(const config::RigConfig& rig, const SimRigOverrides& overrides) {
  const SimRig params = sim_rig_from_config(rig, overrides);
  SimBackends backends;
  backends.bench = std::make_shared<sim::SimBench>(params.bench);
  backends.relays = std::make_unique<sim::SimRelayBank>(params.relays, backends.bench);
  backends.camera = std::make_unique<sim::SimCamera>(backends.bench, params.camera);
  return backends;
}

config::RigConfig default_sim_rig_config() {
  config::RigConfig rig;
  rig.name = "standard simulated bench";
  const std::vector<sim::SimLamp> lamps = sim::standard_lamps();
  for (std::size_t i = 0; i < lamps.size(); ++i) {
    const cv::Vec3d p = lamps[i].position_mm;
    rig.lamps.push_back({lamps[i].name, {p[0], p[1], p[2]}, static_cast<int>(i)});
  }
  rig.relays.backend = "sim";
  rig.relays.params = config::SimRelays{};
  rig.camera.backend = "sim";
  rig.camera.params = config::SimCamera{};
  return rig;
}

}  // namespace horizon::drivers
