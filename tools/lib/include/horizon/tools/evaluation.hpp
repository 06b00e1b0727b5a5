#pragma once

// `horizon eval`: how well maps predict cast shadows, measured on a synthetic
// capture against the simulated bench's exact answer. Four sets of maps are
// relit at each light and their cast-shadow masks compared with the true one:
// the captured horizon maps (the pipeline's rule and the other ridge rule),
// the baseline of integrating the estimated normals into a height field and
// taking exact horizons from it, and the ground-truth horizon maps (the
// ceiling the 8-direction interpolation allows).

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "horizon/pipeline/relight.hpp"
#include "horizon/pipeline/runner.hpp"
#include "horizon/sim/lamps.hpp"
#include "horizon/sim/renderer.hpp"
#include "horizon/tools/synthetic_session.hpp"
#include "horizon/tools/truth_metrics.hpp"

namespace horizon::tools {

// ---- lights -----------------------------------------------------------------

// Far enough that the lamp's direction varies by under 0.01 degrees over the
// bench's view: the simulator's stand-in for a directional light.
inline constexpr double kFarLampDistanceMm = 1e6;

// A lamp of the simulator at `distance_mm` from the origin toward a compass
// azimuth and elevation, with the intensity that gives irradiance 1 on a
// surface facing it (as a standard lamp at 700 mm).
sim::SimLamp far_lamp(const std::string& name, double azimuth_deg, double elevation_deg,
                      double distance_mm = kFarLampDistanceMm);

// Groups of lights, in the order the table lists them.
inline constexpr const char* kCapturedGroup = "captured";
inline constexpr const char* kAllNovelGroup = "novel";  // every novel light

struct EvaluationLight {
  std::string group;  // "captured", "novel-20", "novel-30", "novel-60", "novel-45-between"
  std::string name;   // the lamp's name, or e.g. "NNE el 45" for a novel light
  pipeline::RelightLight light;  // what the maps are relit with
  sim::SimLamp lamp;             // what the simulator's truth is shaded with
  int captured_lamp = -1;        // index into GroundTruth::lamps for a captured lamp
};

// The rig's lamps as positional lights at their true positions (truth.lamps order).
std::vector<EvaluationLight> captured_lights(const sim::GroundTruth& truth);

// Directional lights at elevations 20, 30 and 60 degrees at the eight standard
// azimuths, and at 45 degrees at the eight azimuths between them (22.5, 67.5,
// ...): 32 lights, in that order.
std::vector<EvaluationLight> novel_lights();

struct LightGroup {
  std::string id;
  std::string label;  // the table's row label
};

// captured, novel-20, novel-30, novel-60, novel-45-between, novel (all).
const std::vector<LightGroup>& light_groups();

// The true cast and attached shadow at a light: the cached shading of a
// captured lamp, else the renderer's march toward the (far) lamp.
struct TrueShadow {
  cv::Mat cast;      // CV_8UC1, 255 = in cast shadow
  cv::Mat attached;  // CV_8UC1, 255 = attached shadow
};
TrueShadow true_shadow(const SyntheticCapture& capture, const EvaluationLight& light);

// ---- the evaluation ---------------------------------------------------------

struct MapSetInfo {
  std::string id;     // "captured", "captured-highest" (or "captured-first"), "baseline", "truth"
  std::string label;  // the table's column heading
  std::string description;  // one sentence for the report
  bool available = false;   // false: no horizon maps (e.g. a stage not implemented); scores absent
};

struct LightResult {
  EvaluationLight light;
  int true_cast_px = 0;  // over the compared pixels
  int compared_px = 0;   // estimated normal valid and not in true attached shadow
  std::vector<std::optional<ShadowScores>> scores;  // per map set, in Evaluation::map_sets order
};

struct GroupResult {
  LightGroup group;
  int lights = 0;
  std::vector<std::optional<ShadowScores>> means;  // per map set
};

struct Evaluation {
  std::string scene;
  std::string noise;
  std::uint64_t seed = 0;
  cv::Size size;
  std::string pipeline_version;
  nlohmann::json pipeline_parameters = nlohmann::json::object();
  std::vector<MapSetInfo> map_sets;
  std::vector<LightResult> lights;
  std::vector<GroupResult> groups;
  NormalErrors normals;  // over pixels whose true surface is lit by >= 3 lamps
  std::vector<pipeline::StageTiming> pipeline_timings;
  std::vector<pipeline::StageTiming> evaluation_timings;  // baseline, truth, relighting, ...
};

struct EvaluationOptions {
  pipeline::PipelineParams params;
  std::string noise = "realistic";  // recorded in the report only
};

// Runs the pipeline on the capture's session and scores every map set at every
// light. `progress` gets a stage name and the fraction of the whole job done.
Evaluation evaluate(const SyntheticCapture& capture, const EvaluationOptions& options = {},
                    const pipeline::ProgressCallback& progress = {});

// Group means over the lights (called by evaluate; public for tests).
std::vector<GroupResult> group_means(const std::vector<LightResult>& lights, std::size_t map_sets);

// ---- the report -------------------------------------------------------------

inline constexpr const char* kEvaluationFormat = "horizon-eval/1";

nlohmann::json to_json(const Evaluation& evaluation);

// The table `horizon eval` prints (docs/quality.md, "horizon eval").
std::string format_table(const Evaluation& evaluation);

}  // namespace horizon::tools
