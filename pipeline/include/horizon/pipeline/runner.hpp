#pragma once

// The pipeline's single entry point: a loaded session in, every intermediate
// and the maps out. Used in-process by the daemon and offline by
// `horizon process`.

#include <functional>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "horizon/pipeline/estimated_field.hpp"
#include "horizon/pipeline/geometry.hpp"
#include "horizon/pipeline/height_field.hpp"
#include "horizon/pipeline/horizon.hpp"
#include "horizon/pipeline/io/maps.hpp"
#include "horizon/pipeline/io/session.hpp"
#include "horizon/pipeline/linearise.hpp"
#include "horizon/pipeline/normals.hpp"
#include "horizon/pipeline/reference.hpp"
#include "horizon/pipeline/ridges.hpp"
#include "horizon/pipeline/shadows.hpp"

namespace horizon::pipeline {

// Every parameter of every stage, in one place (docs/pipeline.md).
struct PipelineParams {
  LinearisationParams linearisation;
  GeometryParams geometry;
  ReferenceParams reference;
  FieldEstimateParams field_estimate;  // sessions without a white reference
  NormalParams normals;
  ShadowParams shadows;
  RidgeParams ridges;
  HorizonParams horizon;
  HeightFieldParams height_field;  // horizon.method height_field
};

nlohmann::json to_json(const PipelineParams& params);

struct StageTiming {
  std::string stage;
  double seconds = 0.0;
};

// How the lamps' fields were divided out (stage 2): with the session's white
// reference, or estimated from the targets when it has none.
struct ReferenceSource {
  bool estimated = false;
  std::vector<double> rms_log_residual;  // per lamp, when estimated (EstimatedField)
  std::vector<double> blocks_kept;
};

struct PipelineResult {
  PlaneGeometry geometry;
  ReferenceSource reference;
  std::vector<std::string> lamp_names;       // the eight nearest N, NE, ... NW, in that order
  std::vector<cv::Vec3d> lamp_positions_mm;  // same order
  std::vector<CorrectedImage> corrected;     // same order
  NormalMaps normals;
  std::vector<LampShadows> shadows;  // same order as the lamps
  std::vector<LampRidges> ridges;    // same order
  std::vector<HorizonMap> horizons;  // N, NE, ... NW (height field: 8, 16 or 32 points from N)
  HeightField height;                // horizon.method height_field; empty otherwise
  // A dome's lights beyond the eight (an import with --pick all): corrected
  // and their shadows detected with the eight's normals, and used by the
  // horizon stage's agreement; the maps' ridges come from the eight.
  std::vector<std::string> extra_lamp_names;
  std::vector<cv::Vec3d> extra_lamp_positions_mm;
  std::vector<CorrectedImage> extra_corrected;
  std::vector<LampShadows> extra_shadows;
  std::vector<StageTiming> timings;
};

// A session the pipeline cannot process; what() says why and names the lamp or image.
class PipelineError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Called with a stage name and the fraction of the whole run done so far.
using ProgressCallback = std::function<void(std::string_view stage, double fraction)>;

// The pipeline version recorded in maps.json.
std::string_view pipeline_version();

PipelineResult run_pipeline(const Session& session, const PipelineParams& params = {},
                            const ProgressCallback& progress = {});

// The maps folder contents for a result.
Maps to_maps(const PipelineResult& result, const Session& session, const PipelineParams& params,
             const std::string& session_sha256);

}  // namespace horizon::pipeline
