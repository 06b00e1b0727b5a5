#include "horizon/pipeline/runner.hpp"

#include <algorithm>
#include <chrono>
#include <utility>

#include "horizon/pipeline/geometry.hpp"
#include "horizon/pipeline/integrate.hpp"
#include "horizon/pipeline/io/compass_pick.hpp"
#include "horizon/pipeline/io/directions.hpp"

namespace horizon::pipeline {
namespace {

class StageClock {
 public:
  StageClock(PipelineResult& result, const ProgressCallback& progress)
      : result_(result), progress_(progress) {}

  // Runs one stage, reporting its start and recording its wall time.
  template <typename Work>
  void run(const char* stage, double fraction_before, Work&& work) {
    if (progress_)
      progress_(stage, fraction_before);
    const auto start = std::chrono::steady_clock::now();
    try {
      work();
    } catch (const cv::Exception& error) {
      // OpenCV reports bad input as exceptions; say which stage met it.
      throw PipelineError(std::string(stage) + ": " + error.err);
    }
    const std::chrono::duration<double> elapsed = std::chrono::steady_clock::now() - start;
    result_.timings.push_back({stage, elapsed.count()});
  }

 private:
  PipelineResult& result_;
  const ProgressCallback& progress_;
};

PlaneGeometry session_geometry(const Session& session, const GeometryParams& params) {
  const SessionGeometry& geometry = session.manifest.geometry;
  try {
    if (geometry.homography_px_to_mm)
      return explicit_geometry(*geometry.homography_px_to_mm);
    if (!geometry.checkerboard) {
      throw PipelineError(
          "session.json has no geometry: it needs a checkerboard block or "
          "homography_px_to_mm");
    }
    if (session.images.checkerboard.empty()) {
      throw PipelineError("session has no checkerboard image (" + geometry.checkerboard->image +
                          ")");
    }
    const CheckerboardSpec board{geometry.checkerboard->inner_cols,
                                 geometry.checkerboard->inner_rows,
                                 geometry.checkerboard->square_mm};
    return fit_checkerboard(session.images.checkerboard, board, params);
  } catch (const GeometryError& error) {
    throw PipelineError(std::string("geometry: ") + error.what());
  }
}

const cv::Mat& lamp_image(const std::map<std::string, cv::Mat>& images, const std::string& lamp,
                          const char* kind) {
  const auto it = images.find(lamp);
  if (it == images.end() || it->second.empty()) {
    throw PipelineError(std::string("session has no ") + kind + " image for lamp " + lamp);
  }
  return it->second;
}

// The session's lamps, the eight compass ones first in the standard order N,
// NE, ... NW, then every other (a dome's lights beyond eight) in session
// order. Lamps named by the compass are taken by name; otherwise (an import
// with --pick all names them L01, L02, ...) the eight nearest the compass
// azimuths, as `horizon import --pick compass` chooses them.
void collect_lamps(const Session& session, PipelineResult& result) {
  const auto& lamps = session.manifest.lamps;
  std::vector<size_t> primary;
  for (const StandardDirection& direction : kStandardDirections) {
    const auto lamp = std::find_if(lamps.begin(), lamps.end(), [&](const SessionLamp& candidate) {
      return candidate.name == direction.name;
    });
    if (lamp != lamps.end())
      primary.push_back(static_cast<size_t>(lamp - lamps.begin()));
  }
  if (primary.size() != kStandardDirections.size()) {
    if (lamps.size() < kStandardDirections.size()) {
      throw PipelineError("session.json has " + std::to_string(lamps.size()) +
                          " lamps: the pipeline needs one near each of the eight compass "
                          "directions N, NE, ... NW");
    }
    std::vector<cv::Vec3d> positions;
    for (const SessionLamp& lamp : lamps)
      positions.push_back(lamp.position_mm);
    primary.clear();
    for (const CompassPick& pick : pick_compass(positions))
      primary.push_back(pick.light);
  }
  std::vector<bool> taken(lamps.size(), false);
  for (size_t index : primary)
    taken[index] = true;
  for (size_t index = 0; index < lamps.size(); ++index) {
    if (!taken[index])
      primary.push_back(index);
  }
  for (size_t index : primary) {
    result.lamp_names.push_back(lamps[index].name);
    result.lamp_positions_mm.push_back(lamps[index].position_mm);
  }
}

// Moves the lamps beyond the eight compass ones (collect_lamps' order) and
// their corrected images to the result's extra lamps.
void split_extra_lamps(PipelineResult& result) {
  const auto eight = static_cast<std::ptrdiff_t>(kStandardDirections.size());
  result.extra_lamp_names.assign(result.lamp_names.begin() + eight, result.lamp_names.end());
  result.extra_lamp_positions_mm.assign(result.lamp_positions_mm.begin() + eight,
                                        result.lamp_positions_mm.end());
  result.extra_corrected.assign(std::make_move_iterator(result.corrected.begin() + eight),
                                std::make_move_iterator(result.corrected.end()));
  result.lamp_names.resize(kStandardDirections.size());
  result.lamp_positions_mm.resize(kStandardDirections.size());
  result.corrected.resize(kStandardDirections.size());
}

CorrectedImage correct_lamp(const Session& session, size_t k, const cv::Mat& dark,
                            const PipelineResult& result, const PipelineParams& params) {
  const std::string& lamp = result.lamp_names[k];
  const LampImages images{lamp_image(session.images.target, lamp, "target"),
                          lamp_image(session.images.white, lamp, "white reference")};
  try {
    return correct_with_reference(images, dark, session.manifest.camera,
                                  result.lamp_positions_mm[k], result.geometry.px_to_mm,
                                  params.reference, params.linearisation);
  } catch (const std::invalid_argument& error) {
    throw PipelineError("lamp " + lamp + ": " + error.what());
  }
}

// Stage 2 for a session without a white reference: each lamp's field
// estimated from the targets (estimated_field.hpp), then divided out as a
// card would be.
void correct_without_white(const Session& session, const cv::Mat& dark, PipelineResult& result,
                           const PipelineParams& params) {
  const size_t lamps = result.lamp_names.size();
  std::vector<cv::Mat> targets(lamps), clipped(lamps);
  for (size_t k = 0; k < lamps; ++k) {
    const cv::Mat& stored = lamp_image(session.images.target, result.lamp_names[k], "target");
    if (!dark.empty() && dark.size() != stored.size())
      throw PipelineError("lamp " + result.lamp_names[k] +
                          ": target and dark frame differ in size");
    LinearImage linear = linearise(stored, session.manifest.camera, params.linearisation);
    if (!dark.empty())
      linear.value -= dark;
    targets[k] = std::move(linear.value);
    clipped[k] = std::move(linear.saturated);
  }
  std::vector<EstimatedField> fields;
  try {
    fields = estimate_lamp_fields(targets, clipped, result.lamp_positions_mm,
                                  result.geometry.px_to_mm, params.field_estimate);
  } catch (const std::invalid_argument& error) {
    throw PipelineError(std::string("the session has no white reference, and ") + error.what());
  }
  result.reference.estimated = true;
  for (size_t k = 0; k < lamps; ++k) {
    result.corrected.push_back(correct_with_field(targets[k], clipped[k], fields[k].white,
                                                  result.lamp_positions_mm[k],
                                                  result.geometry.px_to_mm));
    result.reference.rms_log_residual.push_back(fields[k].rms_log_residual);
    result.reference.blocks_kept.push_back(fields[k].blocks_kept);
    targets[k].release();
  }
}

// Runs work(k) for every lamp on OpenCV's workers (parallel loops nested
// inside run serially there).
template <typename Work>
void for_each_lamp(size_t lamps, Work&& work) {
  cv::parallel_for_(cv::Range(0, static_cast<int>(lamps)), [&](const cv::Range& range) {
    for (int k = range.start; k < range.end; ++k)
      work(static_cast<size_t>(k));
  });
}

// Every light's shadows and position, a dome's extras first and the eight
// last: where observations conflict (a detection error), the agreement's
// repeated corrections end nearest the last ones, and the eight's are the
// ones the maps were built on.
struct EveryLight {
  std::vector<LampShadows> shadows;
  std::vector<cv::Vec3d> positions_mm;
};

EveryLight every_light(const PipelineResult& result) {
  EveryLight all{result.extra_shadows, result.extra_lamp_positions_mm};
  all.shadows.insert(all.shadows.end(), result.shadows.begin(), result.shadows.end());
  all.positions_mm.insert(all.positions_mm.end(), result.lamp_positions_mm.begin(),
                          result.lamp_positions_mm.end());
  return all;
}

void agree_with_every_light(PipelineResult& result, const PipelineParams& params,
                            const cv::Mat& world_mm) {
  const EveryLight all = every_light(result);
  agree_with_shadows(result.horizons, all.shadows, all.positions_mm, result.geometry.px_to_mm,
                     world_mm, params.horizon.agreement_margin_deg);
}

// horizon.method height_field: every light's ridges (a dome's extras too)
// fitted with the normals, the exact horizons of the heights, then the
// captured shadows' agreement, which wins where it is certain.
void horizons_of_height_field(PipelineResult& result, const PipelineParams& params,
                              const cv::Mat& world_mm) {
  const cv::Matx33d& px_to_mm = result.geometry.px_to_mm;
  std::vector<LampRidges> ridges = result.ridges;
  ridges.resize(result.ridges.size() + result.extra_shadows.size());
  for_each_lamp(result.extra_shadows.size(), [&](size_t k) {
    ridges[result.ridges.size() + k] = find_ridges(
        result.extra_shadows[k], result.extra_lamp_positions_mm[k], px_to_mm, params.ridges);
  });
  const EveryLight all = every_light(result);  // the fit takes them in any order
  result.height = fit_height_field(result.normals, ridges, all.shadows, all.positions_mm, px_to_mm,
                                   params.height_field);
  const std::vector<StandardDirection> points = compass_points(params.horizon.directions);
  std::vector<double> azimuths;
  for (const StandardDirection& point : points)
    azimuths.push_back(point.azimuth_deg);
  std::vector<cv::Mat> horizons =
      horizons_from_heights(result.height.height_mm, px_to_mm, azimuths);
  result.horizons.clear();
  for (size_t k = 0; k < horizons.size(); ++k)
    result.horizons.push_back({points[k].name, points[k].azimuth_deg, horizons[k], {}, {}});
  if (params.horizon.agree_with_shadows)
    agree_with_every_light(result, params, world_mm);
}

}  // namespace

std::string_view pipeline_version() {
  return "horizon-pipeline/0.1";
}

nlohmann::json to_json(const PipelineParams& p) {
  return {
      {"linearisation", {{"saturation_fraction", p.linearisation.saturation_fraction}}},
      {"geometry", {{"max_rms_mm", p.geometry.max_rms_mm}}},
      {"reference", {{"min_reference_fraction", p.reference.min_reference_fraction}}},
      {"field_estimate",
       {{"blocks_across", p.field_estimate.blocks_across},
        {"polynomial_degree", p.field_estimate.polynomial_degree},
        {"trim_sigmas", p.field_estimate.trim_sigmas},
        {"rounds", p.field_estimate.rounds},
        {"median_albedo", p.field_estimate.median_albedo}}},
      {"normals",
       {{"min_lamps", p.normals.min_lamps},
        {"shadow_fraction", p.normals.shadow_fraction},
        {"shadow_ratio", p.normals.shadow_ratio},
        {"min_cosine", p.normals.min_cosine},
        {"drop_highlights", p.normals.drop_highlights},
        {"highlight_ratio", p.normals.highlight_ratio},
        {"min_glint_excess", p.normals.min_glint_excess}}},
      {"shadows",
       {{"ratio_range", p.shadows.ratio_range},
        {"min_shadow_fraction", p.shadows.min_shadow_fraction},
        {"fallback_ratio", p.shadows.fallback_ratio},
        {"min_ratio", p.shadows.min_ratio},
        {"max_ratio", p.shadows.max_ratio},
        {"attached_max_cosine", p.shadows.attached_max_cosine},
        {"min_cast_area_px", p.shadows.min_cast_area_px},
        {"grazing",
         {{"grow_to_terminator", p.shadows.grazing.grow_to_terminator},
          {"max_cosine", p.shadows.grazing.max_cosine},
          {"cosine_tolerance", p.shadows.grazing.cosine_tolerance},
          {"max_ambient_multiple", p.shadows.grazing.max_ambient_multiple},
          {"max_steps_px", p.shadows.grazing.max_steps_px}}}}},
      {"ridges",
       {{"aperture_beta_deg", p.ridges.aperture_beta_deg},
        {"aperture_cutoff_px", p.ridges.aperture_cutoff_px},
        {"max_shadow_length_px", p.ridges.max_shadow_length_px},
        {"link_gap_px", p.ridges.link_gap_px},
        {"smoothing_radius_px", p.ridges.smoothing_radius_px}}},
      {"horizon",
       {{"method", p.horizon.method == HorizonParams::Method::ridges ? "ridges" : "height_field"},
        {"directions", p.horizon.directions},
        {"rule",
         p.horizon.rule == HorizonParams::Rule::first_ridge ? "first_ridge" : "highest_ridge"},
        {"combine_radius_px", p.horizon.combine_radius_px},
        {"opposing_span", p.horizon.opposing_span},
        {"agree_with_shadows", p.horizon.agree_with_shadows},
        {"agreement_margin_deg", p.horizon.agreement_margin_deg}}},
      {"height_field",
       {{"shadow_weight", p.height_field.shadow_weight},
        {"untrusted_step_weight", p.height_field.untrusted_step_weight},
        {"rounds", p.height_field.rounds},
        {"max_iterations", p.height_field.max_iterations},
        {"tolerance", p.height_field.tolerance}}},
  };
}

PipelineResult run_pipeline(const Session& session, const PipelineParams& params,
                            const ProgressCallback& progress) {
  PipelineResult result;
  StageClock clock(result, progress);
  collect_lamps(session, result);
  clock.run("geometry", 0.0, [&] { result.geometry = session_geometry(session, params.geometry); });
  clock.run("reference", 0.1, [&] {
    cv::Mat dark;
    if (!session.images.dark.empty()) {
      dark = linearise(session.images.dark, session.manifest.camera, params.linearisation).value;
    }
    if (session.manifest.white_reference == WhiteReference::None) {
      correct_without_white(session, dark, result, params);
    } else {
      for (size_t k = 0; k < result.lamp_names.size(); ++k)
        result.corrected.push_back(correct_lamp(session, k, dark, result, params));
    }
    split_extra_lamps(result);
  });
  clock.run("normals", 0.5, [&] {
    result.normals = estimate_normals(result.corrected, result.lamp_positions_mm,
                                      result.geometry.px_to_mm, params.normals);
  });
  // The lamps' shadows and ridges are independent of each other: one lamp per
  // worker keeps both cores busy through the parts of each that are serial
  // (region fills, histogram merges).
  // Every lamp's shadows and every direction's sweep need each pixel's world
  // position: computed once for all.
  cv::Mat world_mm;
  clock.run("shadows", 0.6, [&] {
    world_mm = world_positions(result.geometry.px_to_mm, result.normals.normals.size());
    result.shadows = detect_shadows(result.corrected, result.normals, result.lamp_positions_mm,
                                    world_mm, params.shadows);
    if (!result.extra_corrected.empty()) {
      result.extra_shadows =
          detect_shadows(result.extra_corrected, result.normals, result.extra_lamp_positions_mm,
                         world_mm, params.shadows);
    }
  });
  clock.run("ridges", 0.7, [&] {
    result.ridges.resize(result.shadows.size());
    for_each_lamp(result.shadows.size(), [&](size_t k) {
      result.ridges[k] = find_ridges(result.shadows[k], result.lamp_positions_mm[k],
                                     result.geometry.px_to_mm, params.ridges);
    });
  });
  clock.run("horizon", 0.85, [&] {
    if (params.horizon.method == HorizonParams::Method::height_field) {
      horizons_of_height_field(result, params, world_mm);
      return;
    }
    result.horizons = horizon_maps(result.shadows, result.ridges, result.lamp_positions_mm,
                                   result.geometry.px_to_mm, world_mm, params.horizon);
    // Every light's shadows constrain the horizons, not only the eight
    // whose ridges the maps were walked from: the agreement again, with all.
    // The eight go last: where observations conflict (a detection error),
    // the repeated corrections end nearest the last ones, and the eight's
    // are the ones the walk was built on.
    if (!result.extra_shadows.empty() && params.horizon.agree_with_shadows)
      agree_with_every_light(result, params, world_mm);
  });
  if (progress)
    progress("done", 1.0);
  return result;
}

namespace {

std::vector<std::string> all_lamp_names(const PipelineResult& result) {
  std::vector<std::string> names = result.lamp_names;
  names.insert(names.end(), result.extra_lamp_names.begin(), result.extra_lamp_names.end());
  return names;
}

}  // namespace

Maps to_maps(const PipelineResult& result, const Session& session, const PipelineParams& params,
             const std::string& session_sha256) {
  Maps maps;
  maps.width = result.normals.normals.cols;
  maps.height = result.normals.normals.rows;
  maps.homography_px_to_mm = result.geometry.px_to_mm;
  maps.normals = result.normals.normals;
  maps.albedo = result.normals.albedo;
  maps.directions = result.horizons;
  maps.session_id = session.manifest.id;
  maps.session_sha256 = session_sha256;
  maps.pipeline_version = std::string(pipeline_version());
  maps.pipeline_parameters = to_json(params);
  if (result.reference.estimated) {
    // Said in maps.json (an added key): the albedo is relative, and how well
    // each lamp's field fitted.
    maps.extra["reference_correction"] = {{"source", "estimated_from_targets"},
                                          {"albedo", "relative"},
                                          {"lamps", all_lamp_names(result)},
                                          {"rms_log_residual", result.reference.rms_log_residual},
                                          {"blocks_kept", result.reference.blocks_kept}};
  }
  return maps;
}

}  // namespace horizon::pipeline
