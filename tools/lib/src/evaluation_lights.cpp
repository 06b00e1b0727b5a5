// The lights of `horizon eval`, their true shadows, and the group means:
// everything of the evaluation that does not need the pipeline's later stages.

#include <array>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "horizon/pipeline/io/directions.hpp"
#include "horizon/tools/evaluation.hpp"

namespace horizon::tools {
namespace {

constexpr double kRadians = std::numbers::pi / 180.0;

// The sixteen-point compass names of the azimuths between the standard ones.
constexpr std::array<const char*, 8> kBetweenNames{"NNE", "ENE", "ESE", "SSE",
                                                   "SSW", "WSW", "WNW", "NNW"};

EvaluationLight directional(const std::string& group, const std::string& compass,
                            double azimuth_deg, double elevation_deg) {
  std::ostringstream name;
  name << compass << " el " << elevation_deg;
  EvaluationLight light;
  light.group = group;
  light.name = name.str();
  light.light.kind = pipeline::RelightLight::Kind::directional;
  light.light.azimuth_deg = azimuth_deg;
  light.light.elevation_deg = elevation_deg;
  light.lamp = far_lamp(light.name, azimuth_deg, elevation_deg);
  return light;
}

}  // namespace

sim::SimLamp far_lamp(const std::string& name, double azimuth_deg, double elevation_deg,
                      double distance_mm) {
  if (!(elevation_deg > 0.0 && elevation_deg <= 90.0) || !(distance_mm > 0.0)) {
    throw std::invalid_argument("far_lamp: elevation must be in (0, 90] and distance positive");
  }
  const double a = azimuth_deg * kRadians;
  const double e = elevation_deg * kRadians;
  const cv::Vec3d direction(std::sin(a) * std::cos(e), std::cos(a) * std::cos(e), std::sin(e));
  const double scale = distance_mm / sim::kReferenceDistanceMm;
  return {name, distance_mm * direction, scale * scale};
}

std::vector<EvaluationLight> captured_lights(const sim::GroundTruth& truth) {
  std::vector<EvaluationLight> lights;
  for (std::size_t k = 0; k < truth.lamps.size(); ++k) {
    const sim::LampTruth& lamp = truth.lamps[k];
    EvaluationLight light;
    light.group = kCapturedGroup;
    light.name = lamp.name;
    light.light.kind = pipeline::RelightLight::Kind::positional;
    light.light.position_mm = lamp.position_mm;
    // The direction seen from the origin, for the report (every pixel has its own).
    const cv::Vec3d& p = lamp.position_mm;
    light.light.azimuth_deg = std::fmod(std::atan2(p[0], p[1]) / kRadians + 360.0, 360.0);
    light.light.elevation_deg = std::atan2(p[2], std::hypot(p[0], p[1])) / kRadians;
    light.lamp = {lamp.name, lamp.position_mm, 1.0};
    light.captured_lamp = static_cast<int>(k);
    lights.push_back(light);
  }
  return lights;
}

std::vector<EvaluationLight> novel_lights() {
  std::vector<EvaluationLight> lights;
  for (const double elevation : {20.0, 30.0, 60.0}) {
    const std::string group = "novel-" + std::to_string(static_cast<int>(elevation));
    for (const pipeline::StandardDirection& direction : pipeline::kStandardDirections) {
      lights.push_back(directional(group, direction.name, direction.azimuth_deg, elevation));
    }
  }
  for (std::size_t k = 0; k < kBetweenNames.size(); ++k) {
    const double azimuth = 22.5 + 45.0 * static_cast<double>(k);
    lights.push_back(directional("novel-45-between", kBetweenNames[k], azimuth, 45.0));
  }
  return lights;
}

const std::vector<LightGroup>& light_groups() {
  static const std::vector<LightGroup> groups{
      {kCapturedGroup, "captured lamps (8, positional)"},
      {"novel-20", "novel 20° (8 azimuths)"},
      {"novel-30", "novel 30° (8 azimuths)"},
      {"novel-60", "novel 60° (8 azimuths)"},
      {"novel-45-between", "novel 45° between (8 azimuths)"},
      {kAllNovelGroup, "novel lights (all 32)"},
  };
  return groups;
}

TrueShadow true_shadow(const SyntheticCapture& capture, const EvaluationLight& light) {
  if (light.captured_lamp >= 0) {
    const sim::LampTruth& lamp =
        capture.truth.lamps.at(static_cast<std::size_t>(light.captured_lamp));
    return {lamp.cast, lamp.attached};
  }
  if (!capture.renderer) {
    throw std::invalid_argument("true_shadow: the capture keeps no renderer for novel lights");
  }
  sim::LampShading shading = capture.renderer->shade(light.lamp);
  return {shading.cast, shading.attached};
}

std::vector<GroupResult> group_means(const std::vector<LightResult>& lights, std::size_t map_sets) {
  std::vector<GroupResult> groups;
  for (const LightGroup& group : light_groups()) {
    GroupResult result{group, 0, {}};
    std::vector<std::vector<ShadowScores>> per_set(map_sets);
    std::vector<bool> complete(map_sets, true);
    for (const LightResult& light : lights) {
      const bool member = light.light.group == group.id ||
                          (group.id == kAllNovelGroup && light.light.captured_lamp < 0);
      if (!member)
        continue;
      ++result.lights;
      for (std::size_t s = 0; s < map_sets; ++s) {
        if (s < light.scores.size() && light.scores[s]) {
          per_set[s].push_back(*light.scores[s]);
        } else {
          complete[s] = false;
        }
      }
    }
    for (std::size_t s = 0; s < map_sets; ++s) {
      if (result.lights > 0 && complete[s]) {
        result.means.emplace_back(mean_scores(per_set[s]));
      } else {
        result.means.emplace_back(std::nullopt);
      }
    }
    groups.push_back(result);
  }
  return groups;
}

}  // namespace horizon::tools
