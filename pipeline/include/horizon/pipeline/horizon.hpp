#pragma once

// Steps 6 and 7 of DESIGN.md: the ridges of the eight lamps combined into a
// horizon map per standard azimuth, by sweeps along lines in that direction.

#include <vector>

#include "horizon/pipeline/io/maps.hpp"
#include "horizon/pipeline/ridges.hpp"
#include "horizon/pipeline/shadows.hpp"

namespace horizon::pipeline {

struct HorizonParams {
  enum class Method {
    ridges,        // the paper's: sweeps from the ridges (`rule` below)
    height_field,  // exact horizons of the fitted height field (height_field.hpp)
  };
  // Measured on every preset (docs/quality.md), the height field predicts
  // novel lights' shadows better than the ridges by either rule, most
  // between the eight azimuths; the captured lamps' agreement keeps the
  // captured shadows as they were.
  Method method = Method::height_field;
  // Horizon maps of the height field method: 8, 16 or 32 compass points. The
  // ridges method makes the eight standard ones.
  int directions = 16;
  enum class Rule {
    first_ridge,    // the paper's: the first valid ridge met walking toward the lamp
    highest_ridge,  // the highest horizon over every valid ridge within reach
  };
  // Measured on every preset (docs/quality.md), the highest ridge predicts
  // novel lights' shadows slightly better and captured ones as well.
  Rule rule = Rule::highest_ridge;
  // Heights of the direction's own lamp's ridges are averaged with its two
  // neighbours' ridges within this radius. The paper's 5 px measured worse
  // at novel lights on every preset than the neighbours' ridges touching the
  // pixel (1 px): on a rounded rim the neighbours' ridges lie elsewhere on
  // it, at other heights.
  double combine_radius_px = 1.0;
  // Ridges of the lamps within this many steps of the opposite lamp stop the
  // walk: 2 is the paper's five lamps, 1 the three facing the direction
  // (the two at right angles see the bump's sides, whose ridges run along
  // the walk and cut it short; measured in docs/quality.md).
  int opposing_span = 1;
  // Every captured image observes the horizon toward its lamp at every pixel:
  // above the lamp's elevation in cast shadow, below it where lit. With this
  // on, the maps are corrected where, interpolated toward the lamp, they
  // contradict what the lamp's image showed (by `agreement_margin_deg`).
  bool agree_with_shadows = true;
  double agreement_margin_deg = 0.5;
};

// `shadows[k]`, `ridges[k]` and `lamps_mm[k]` belong to the lamp of standard
// direction k (N, NE, ... NW).
std::vector<HorizonMap> horizon_maps(const std::vector<LampShadows>& shadows,
                                     const std::vector<LampRidges>& ridges,
                                     const std::vector<cv::Vec3d>& lamps_mm,
                                     const cv::Matx33d& px_to_mm, const HorizonParams& params = {});

// The same with every pixel's world position given (CV_32FC2, as
// world_positions(px_to_mm, size) gives it), so the shadows and the horizon
// maps share one map.
std::vector<HorizonMap> horizon_maps(const std::vector<LampShadows>& shadows,
                                     const std::vector<LampRidges>& ridges,
                                     const std::vector<cv::Vec3d>& lamps_mm,
                                     const cv::Matx33d& px_to_mm, const cv::Mat& world_mm,
                                     const HorizonParams& params = {});

// The agreement step of horizon_maps (docs/pipeline.md) on its own, for any
// number of lamps at any positions: `shadows[k]` was seen under the lamp at
// `lamps_mm[k]`. Each lamp's observation corrects the two maps around its
// azimuth by the least change, repeated until none changes anything. The
// runner gives it a dome's lights beyond the eight (docs/pipeline.md,
// "More lights than eight"). Throws std::invalid_argument on mismatched input.
void agree_with_shadows(std::vector<HorizonMap>& maps, const std::vector<LampShadows>& shadows,
                        const std::vector<cv::Vec3d>& lamps_mm, const cv::Matx33d& px_to_mm,
                        const cv::Mat& world_mm, double margin_deg);

}  // namespace horizon::pipeline
