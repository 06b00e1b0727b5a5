#pragma once

// What a calibration must show before later captures may rely on it: the
// board found with a residual within the pipeline's limit, every lamp
// visibly lighting the white reference, no saturated image.

#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "horizon/daemon/sequencer.hpp"

namespace horizon::daemon {

// A lamp whose light on the white reference (its mean over the dark frame's)
// is below this share of the brightest lamp's fails the calibration. Bulbs of
// one type differ by tens of percent (the sim bench models a 10 % spread, an
// ageing halogen loses some 20 %), so a healthy rig sits well above it; below
// a quarter, the lamp is misaimed, the wrong bulb or failing, and its target
// images would carry a quarter of the others' signal into the reference
// correction. hw-check's 10 % only asks whether a lamp lights at all; a
// calibration is what every later session is corrected with, so it asks more.
inline constexpr double kMinShareOfBrightestLamp = 0.25;

struct CalibrationImages {
  const CapturedImage& dark;
  std::map<std::string, const CapturedImage*> white;  // by lamp
  const CapturedImage& checkerboard;
  const config::CheckerboardConfig& board;
  const SequencerSettings& settings;
};

// The checks as calibration.json keeps them (board, lamps, saturation), or
// JobFailure "calibration_check_failed" naming the lamp or the board problem
// (with the same numbers, kept with the failed set).
nlohmann::json check_calibration(const CalibrationImages& images);

}  // namespace horizon::daemon
