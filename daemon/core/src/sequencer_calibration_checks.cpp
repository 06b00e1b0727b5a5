#include "sequencer_calibration_checks.hpp"

#include <algorithm>
#include <cstdio>

#include "horizon/pipeline/geometry.hpp"
#include "sequencer_impl.hpp"

namespace horizon::daemon {

namespace {

std::string percent(double fraction) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f %%", 100.0 * fraction);
  return text;
}

// The board's fit, or the reason it failed (empty when it passed).
std::string check_board(const CalibrationImages& images, nlohmann::json& checks) {
  const pipeline::CheckerboardSpec spec{images.board.inner_cols, images.board.inner_rows,
                                        images.board.square_mm};
  const pipeline::GeometryParams& limits = images.settings.pipeline.geometry;
  nlohmann::json board = {{"inner_corners", {spec.inner_cols, spec.inner_rows}},
                          {"square_mm", spec.square_mm},
                          {"max_rms_mm", limits.max_rms_mm}};
  std::string problem;
  try {
    const pipeline::PlaneGeometry geometry =
        pipeline::fit_checkerboard(images.checkerboard.image, spec, limits);
    board["found"] = true;
    board["corners"] = geometry.corners;
    board["rms_mm"] = geometry.rms_mm;
  } catch (const pipeline::GeometryError& error) {
    board["found"] = false;
    board["problem"] = error.what();
    problem = std::string("the checkerboard: ") + error.what() +
              "; check that the whole board is in view, flat and evenly lit";
  }
  checks["board"] = board;
  return problem;
}

// Every lamp's light over the dark frame against the brightest's; the first
// lamp below the share, or empty.
std::string check_lamps(const CalibrationImages& images, nlohmann::json& checks) {
  double brightest = 0.0;
  for (const auto& [lamp, image] : images.white) {
    brightest = std::max(brightest, image->mean - images.dark.mean);
  }
  nlohmann::json lamps = nlohmann::json::object();
  std::string problem;
  for (const auto& [lamp, image] : images.white) {
    const double light = image->mean - images.dark.mean;
    const double share = brightest > 0.0 ? light / brightest : 0.0;
    lamps[lamp] = {{"mean", image->mean},
                   {"light_over_dark", light},
                   {"share_of_brightest", share},
                   {"saturated_fraction", image->saturated_fraction}};
    if (share < kMinShareOfBrightestLamp && problem.empty()) {
      problem = "lamp " + lamp + " lights the white reference with only " + percent(share) +
                " of the brightest lamp's light (at least " + percent(kMinShareOfBrightestLamp) +
                "); check that it is aimed at the target and that its bulb is the right one";
    }
  }
  checks["lamps"] = lamps;
  checks["dark_mean"] = images.dark.mean;
  checks["min_share_of_brightest"] = kMinShareOfBrightestLamp;
  return problem;
}

std::string check_saturation(const CalibrationImages& images, nlohmann::json& checks) {
  const double limit = images.settings.capture.max_saturated_fraction;
  double worst = images.checkerboard.saturated_fraction;
  std::string worst_name = "the checkerboard image";
  for (const auto& [lamp, image] : images.white) {
    if (image->saturated_fraction > worst) {
      worst = image->saturated_fraction;
      worst_name = "the white reference under lamp " + lamp;
    }
  }
  checks["saturation"] = {{"max_fraction", worst}, {"limit", limit}};
  if (worst > limit) {
    return worst_name + " is saturated (" + percent(worst) + " of the pixels at full scale)";
  }
  return "";
}

}  // namespace

nlohmann::json check_calibration(const CalibrationImages& images) {
  nlohmann::json checks = nlohmann::json::object();
  const std::string problems[] = {check_board(images, checks), check_lamps(images, checks),
                                  check_saturation(images, checks)};
  for (const std::string& problem : problems) {
    if (!problem.empty()) {
      checks["passed"] = false;
      throw JobFailure("calibration_check_failed", "the calibration failed its checks: " + problem,
                       checks);
    }
  }
  checks["passed"] = true;
  return checks;
}

}  // namespace horizon::daemon
