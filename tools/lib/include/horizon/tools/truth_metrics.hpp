#pragma once

// Measures of the pipeline's outputs against the simulated bench's exact
// answer, shared by the quality tests and `horizon eval`.

#include <opencv2/core.hpp>
#include <vector>

#include "horizon/pipeline/normals.hpp"
#include "horizon/sim/ground_truth.hpp"

namespace horizon::tools {

// 255 where the true surface is lit (neither cast nor attached shadow) by at
// least `lamps` of the eight lamps.
cv::Mat lit_by_at_least(const sim::GroundTruth& truth, int lamps);

struct NormalErrors {
  double median_deg = 0.0;
  double p95_deg = 0.0;
  double albedo_median_relative = 0.0;
  double missing_fraction = 0.0;  // pixels of the mask without an estimated normal
  int pixels = 0;
};

// Angular error of the estimated normals and relative error of the albedo over
// `mask`; a pixel without an estimate counts as 180 degrees.
NormalErrors normal_errors(const pipeline::NormalMaps& estimated, const sim::GroundTruth& truth,
                           const cv::Mat& mask);

// The value at `fraction` (0..1) of the sorted values (nearest rank below); 0 when empty.
double percentile(std::vector<double> values, double fraction);

// A predicted cast-shadow mask against the true one, over the pixels of a mask.
struct ShadowScores {
  double iou = 1.0;           // |P n T| / |P u T|; 1 when both are empty
  double missed = 0.0;        // |T \ P| / |T|; 0 when T is empty
  double false_shadow = 0.0;  // |P \ T| / |not T|; 0 when every pixel is in T
  int pixels = 0;             // pixels compared
  int predicted = 0;          // |P|
  int truth = 0;              // |T|
  int both = 0;               // |P n T|
};

// `predicted` and `truth` are CV_8UC1, non-zero = in shadow; only pixels where
// `mask` is non-zero count.
ShadowScores shadow_scores(const cv::Mat& predicted, const cv::Mat& truth, const cv::Mat& mask);

// The mean of each rate over a group of lights (pixel counts are summed).
ShadowScores mean_scores(const std::vector<ShadowScores>& scores);

}  // namespace horizon::tools
