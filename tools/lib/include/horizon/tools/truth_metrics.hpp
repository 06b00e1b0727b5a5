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
  // Shadow lengths as a person measures them with a ruler (add_shadow_lengths):
  // the median relative error |L_P - L_T| / L_T over the runs measured, and
  // the runs' errors themselves, so a group's median pools its lights' runs.
  double length_error = 0.0;
  int length_runs = 0;
  std::vector<float> length_errors;
};

// `predicted` and `truth` are CV_8UC1, non-zero = in shadow; only pixels where
// `mask` is non-zero count.
ShadowScores shadow_scores(const cv::Mat& predicted, const cv::Mat& truth, const cv::Mat& mask);

// Measures shadow lengths along lines away from the light: from every pixel
// of `mask` where a true cast shadow starts (the pixel before it toward the
// light, `away_px` being the image direction away from it, is not in cast
// shadow: lit, or the occluder's own attached side), the true run is walked
// to its end; the predicted length is from the same start to where the
// predicted shadow on that line ends, as a ruler laid from the object's edge
// reads it (from the first predicted shadow pixel between 2 px before the
// start and 2 px past the true end to the first pixel predicted lit; 0 when
// none). Both walks read every pixel, in the mask or not: a shadow is
// measured where it is. Runs shorter than `min_length_px` or cut by the
// image's edge are not measured. With `occluders` (the true height in mm,
// CV_32FC1, and a step), only shadows of objects standing at least
// `min_step_mm` above where their shadow starts (the highest of the 3 pixels
// before it) are measured: an object's shadow, not a texture's. Fills
// length_error, length_runs and length_errors.
struct Occluders {
  const cv::Mat* height_mm = nullptr;
  double min_step_mm = 0.0;
};
void add_shadow_lengths(ShadowScores& scores, const cv::Mat& predicted, const cv::Mat& truth,
                        const cv::Mat& mask, cv::Point2d away_px, Occluders occluders = {},
                        int min_length_px = 3);

// The mean of each rate over a group of lights (pixel counts are summed;
// shadow-length errors are pooled and their median taken).
ShadowScores mean_scores(const std::vector<ShadowScores>& scores);

}  // namespace horizon::tools
