// `horizon eval`'s measurement: the pipeline on a synthetic capture, four sets
// of maps relit at 40 lights, each cast-shadow mask scored against the truth.

#include "horizon/tools/evaluation.hpp"

#include <chrono>
#include <utility>

#include "horizon/pipeline/integrate.hpp"
#include "horizon/pipeline/io/directions.hpp"
#include "horizon/pipeline/io/sha256.hpp"

namespace horizon::tools {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

const char* rule_name(pipeline::HorizonParams::Rule rule) {
  return rule == pipeline::HorizonParams::Rule::first_ridge ? "first" : "highest";
}

pipeline::HorizonParams::Rule other_rule(pipeline::HorizonParams::Rule rule) {
  using Rule = pipeline::HorizonParams::Rule;
  return rule == Rule::first_ridge ? Rule::highest_ridge : Rule::first_ridge;
}

// The eight standard directions at least (the height field's maps hold 16 or 32).
bool has_all_directions(const pipeline::Maps& maps) {
  return maps.directions.size() >= pipeline::kStandardDirections.size();
}

struct MapSet {
  MapSetInfo info;
  pipeline::Maps maps;
};

// The same normals and albedo with other horizon maps.
pipeline::Maps with_directions(const pipeline::Maps& maps,
                               std::vector<pipeline::HorizonMap> directions) {
  pipeline::Maps copy = maps;
  copy.directions = std::move(directions);
  return copy;
}

std::vector<pipeline::HorizonMap> baseline_directions(const pipeline::PipelineResult& result) {
  const cv::Matx33d& px_to_mm = result.geometry.px_to_mm;
  const cv::Mat height =
      pipeline::integrate_normals(result.normals.normals, result.normals.valid, px_to_mm);
  const std::array<cv::Mat, 8> horizons = pipeline::horizons_from_heights(height, px_to_mm);
  std::vector<pipeline::HorizonMap> directions;
  for (std::size_t k = 0; k < horizons.size(); ++k) {
    const pipeline::StandardDirection& direction = pipeline::kStandardDirections[k];
    directions.push_back({direction.name, direction.azimuth_deg, horizons[k], {}, {}});
  }
  return directions;
}

class Stopwatch {
 public:
  explicit Stopwatch(std::vector<pipeline::StageTiming>& timings) : timings_(timings) {}
  template <typename Work>
  auto time(const char* stage, Work&& work) {
    const Clock::time_point start = Clock::now();
    auto value = work();
    timings_.push_back({stage, seconds_since(start)});
    return value;
  }

 private:
  std::vector<pipeline::StageTiming>& timings_;
};

// The pipeline's shadows and ridges with horizon maps by the ridges method
// and `rule`: set "captured-first" or "captured-highest".
MapSet ridges_set(const pipeline::PipelineResult& result, const pipeline::Maps& captured,
                  pipeline::HorizonParams params, pipeline::HorizonParams::Rule rule,
                  Stopwatch& watch) {
  params.method = pipeline::HorizonParams::Method::ridges;
  params.rule = rule;
  const bool stages_ran = result.shadows.size() == pipeline::kStandardDirections.size() &&
                          result.ridges.size() == result.shadows.size();
  std::vector<pipeline::HorizonMap> maps;
  if (stages_ran) {
    maps = watch.time(
        rule == pipeline::HorizonParams::Rule::highest_ridge ? "horizon (highest ridge)"
                                                             : "horizon (first ridge)",
        [&] {
          return pipeline::horizon_maps(result.shadows, result.ridges, result.lamp_positions_mm,
                                        result.geometry.px_to_mm, params);
        });
  }
  pipeline::Maps set = with_directions(captured, std::move(maps));
  const bool ok = has_all_directions(set);
  return {{std::string("captured-") + rule_name(rule), rule_name(rule),
           std::string("the pipeline's shadows and ridges, horizon maps by the ") +
               rule_name(rule) + " ridge rule",
           ok},
          std::move(set)};
}

std::vector<MapSet> map_sets(const SyntheticCapture& capture,
                             const pipeline::PipelineResult& result,
                             const EvaluationOptions& options, Stopwatch& watch) {
  const pipeline::Session& session = capture.session;
  const std::string sha =
      pipeline::sha256_hex(pipeline::session_manifest_to_json(session.manifest).dump(2));
  const pipeline::Maps captured = pipeline::to_maps(result, session, options.params, sha);
  const pipeline::HorizonParams::Rule rule = options.params.horizon.rule;
  const bool height_field =
      options.params.horizon.method == pipeline::HorizonParams::Method::height_field;
  std::vector<MapSet> sets;
  sets.push_back(
      {{"captured", "captured",
        height_field
            ? "the pipeline's horizon maps (height field, " +
                  std::to_string(options.params.horizon.directions) + " directions)"
            : std::string("the pipeline's horizon maps (") + rule_name(rule) + " ridge rule)",
        has_all_directions(captured)},
       captured});

  // Beside the height field, the ridges method by both rules (today's and
  // the paper's); beside the ridges method, its other rule.
  std::vector<pipeline::HorizonParams::Rule> rules;
  if (height_field)
    rules = {pipeline::HorizonParams::Rule::highest_ridge,
             pipeline::HorizonParams::Rule::first_ridge};
  else
    rules = {other_rule(rule)};
  for (const pipeline::HorizonParams::Rule other_rule_of_set : rules)
    sets.push_back(ridges_set(result, captured, options.params.horizon, other_rule_of_set, watch));

  pipeline::Maps baseline = with_directions(
      captured,
      watch.time("baseline (integrate + horizons)", [&] { return baseline_directions(result); }));
  sets.push_back({{"baseline", "baseline",
                   "exact horizons of the height field integrated from the estimated normals",
                   has_all_directions(baseline)},
                  std::move(baseline)});

  pipeline::Maps truth = truth_maps(capture.truth, session.manifest.id, sha);
  const bool truth_ok = has_all_directions(truth);
  sets.push_back({{"truth", "truth",
                   "the ground-truth horizon maps and normals: the ceiling of 8-direction "
                   "interpolation",
                   truth_ok},
                  std::move(truth)});
  return sets;
}

// Pixels that count at a light: an estimated normal, and not in true attached shadow.
cv::Mat compared_pixels(const cv::Mat& valid, const cv::Mat& true_attached) {
  cv::Mat mask;
  cv::bitwise_and(valid, true_attached == 0, mask);
  return mask;
}

struct LightClock {
  double truth_s = 0.0;
  double relight_s = 0.0;
};

// Shadow lengths are measured behind objects at least this tall (1 mm: a
// coin's rim, a stack of card, a string), not behind a texture's pits.
constexpr double kObjectStepMm = 1.0;

// The image direction away from the light at the view's centre, as its
// shadows run (the homography's tilt and the lamp's own position included).
cv::Point2d away_from_light(const SyntheticCapture& capture, const EvaluationLight& light) {
  const cv::Matx33d to_px = capture.truth.homography_px_to_mm.inv();
  const cv::Vec3d& lamp = light.lamp.position_mm;
  const cv::Vec2d away = -cv::normalize(cv::Vec2d(lamp[0], lamp[1]));
  const auto project = [&](cv::Vec2d mm) {
    const cv::Vec3d p = to_px * cv::Vec3d(mm[0], mm[1], 1.0);
    return cv::Point2d(p[0] / p[2], p[1] / p[2]);
  };
  return project(away * 10.0) - project({0.0, 0.0});
}

LightResult score_light(const SyntheticCapture& capture, const EvaluationLight& light,
                        const std::vector<MapSet>& sets, const cv::Mat& valid, LightClock& clock) {
  Clock::time_point start = Clock::now();
  const TrueShadow truth = true_shadow(capture, light);
  clock.truth_s += seconds_since(start);
  start = Clock::now();
  const cv::Mat mask = compared_pixels(valid, truth.attached);
  const cv::Point2d away = away_from_light(capture, light);
  LightResult result;
  result.light = light;
  result.compared_px = cv::countNonZero(mask);
  cv::Mat true_cast;
  cv::bitwise_and(truth.cast, mask, true_cast);
  result.true_cast_px = cv::countNonZero(true_cast);
  for (const MapSet& set : sets) {
    if (!set.info.available) {
      result.scores.emplace_back(std::nullopt);
      continue;
    }
    const pipeline::RelitImage relit = pipeline::relight(set.maps, light.light);
    ShadowScores scores = shadow_scores(relit.cast_shadow, truth.cast, mask);
    add_shadow_lengths(scores, relit.cast_shadow, truth.cast, mask, away,
                       {&capture.truth.height_mm, kObjectStepMm});
    result.scores.emplace_back(std::move(scores));
  }
  clock.relight_s += seconds_since(start);
  return result;
}

}  // namespace

Evaluation evaluate(const SyntheticCapture& capture, const EvaluationOptions& options,
                    const pipeline::ProgressCallback& progress) {
  const auto report = [&](std::string_view stage, double fraction) {
    if (progress)
      progress(stage, fraction);
  };
  Evaluation evaluation;
  evaluation.scene = capture.rig.bench.scene.name;
  evaluation.noise = options.noise;
  evaluation.seed = capture.rig.camera.seed;
  evaluation.size = cv::Size(capture.truth.width, capture.truth.height);
  evaluation.pipeline_version = std::string(pipeline::pipeline_version());
  evaluation.pipeline_parameters = pipeline::to_json(options.params);

  // The pipeline takes about a third of the whole job at the rig's size.
  const pipeline::PipelineResult result = pipeline::run_pipeline(
      capture.session, options.params, [&](std::string_view stage, double fraction) {
        report(stage == "done" ? "pipeline done" : stage, 0.35 * fraction);
      });
  evaluation.pipeline_timings = result.timings;

  report("baseline and other maps", 0.35);
  Stopwatch watch(evaluation.evaluation_timings);
  const std::vector<MapSet> sets = map_sets(capture, result, options, watch);
  for (const MapSet& set : sets) {
    evaluation.map_sets.push_back(set.info);
  }
  evaluation.normals = watch.time("normal errors", [&] {
    return normal_errors(result.normals, capture.truth, lit_by_at_least(capture.truth, 3));
  });

  std::vector<EvaluationLight> lights = captured_lights(capture.truth);
  for (EvaluationLight& light : novel_lights()) {
    lights.push_back(std::move(light));
  }
  LightClock clock;
  for (std::size_t i = 0; i < lights.size(); ++i) {
    report("lights: " + lights[i].group, 0.4 + 0.6 * static_cast<double>(i) / lights.size());
    evaluation.lights.push_back(score_light(capture, lights[i], sets, result.normals.valid, clock));
  }
  evaluation.evaluation_timings.push_back({"true shadows (novel lights)", clock.truth_s});
  evaluation.evaluation_timings.push_back({"relight and score", clock.relight_s});
  evaluation.groups = group_means(evaluation.lights, sets.size());
  report("done", 1.0);
  return evaluation;
}

}  // namespace horizon::tools
