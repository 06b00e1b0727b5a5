#pragma once

// Steps 6 and 7 of DESIGN.md: the ridges of the eight lamps combined into a
// horizon map per standard azimuth, by sweeps along lines in that direction.

#include <vector>

#include "horizon/pipeline/io/maps.hpp"
#include "horizon/pipeline/ridges.hpp"
#include "horizon/pipeline/shadows.hpp"

namespace horizon::pipeline {

struct HorizonParams {
  enum class Rule {
    first_ridge,    // the paper's: the first valid ridge met walking toward the lamp
    highest_ridge,  // the highest horizon over every valid ridge within reach
  };
  Rule rule = Rule::first_ridge;
  // Heights of the direction's own lamp's ridges are averaged with its two
  // neighbours' ridges within this radius.
  double combine_radius_px = 5.0;
};

// `shadows[k]` and `ridges[k]` belong to the lamp of standard direction k (N, NE, ... NW).
std::vector<HorizonMap> horizon_maps(const std::vector<LampShadows>& shadows,
                                     const std::vector<LampRidges>& ridges,
                                     const cv::Matx33d& px_to_mm, const HorizonParams& params = {});

}  // namespace horizon::pipeline
