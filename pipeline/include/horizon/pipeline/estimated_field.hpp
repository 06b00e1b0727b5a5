#pragma once

// Reference correction without a white reference (an imported dome capture,
// docs/pipeline.md "Sessions without a white reference"): each lamp's field
// (its intensity, beam, fall-off beyond the inverse-square law, the lens's
// vignetting) is estimated from the targets themselves, as a smooth surface
// fitted robustly over the parts of the image that look like lit, level
// ground, and then divided out as eq. 1 divides out a white card.
//
// What cannot be known without a card: the absolute albedo (the result is
// relative, the target's median at `median_albedo`), and a field that
// varies as fast as the relief itself. The fit takes the ground as level on
// average: a relief that tilts as a whole reads as a field.

#include <opencv2/core.hpp>
#include <vector>

#include "horizon/pipeline/io/session.hpp"
#include "horizon/pipeline/linearise.hpp"
#include "horizon/pipeline/reference.hpp"

namespace horizon::pipeline {

struct FieldEstimateParams {
  // The image is cut into about this many blocks across (square blocks); a
  // block's median sees through texture, pits and small shadows.
  int blocks_across = 48;
  // Degree of the bivariate polynomial each lamp's log field is fitted with:
  // a reflector's beam and a lens's vignetting vary over the whole view, not
  // within a few blocks.
  int polynomial_degree = 3;
  // Blocks farther from the fit than this many robust standard deviations
  // (1.4826 MAD of the log residuals) are left out of the next round: the
  // object, its shadows and its highlights, where the ground is not level,
  // lit and matte.
  double trim_sigmas = 2.5;
  int rounds = 4;
  // The albedo the target's median block is given (the scale is unknown
  // without a card; 0.5 leaves room up to the maps' albedo_scale of 2).
  double median_albedo = 0.5;
};

struct EstimatedField {
  // CV_32FC1 per lamp: what a white card of albedo 1 would have shown under
  // it, linear, on the same scale as the target, dark frame removed.
  cv::Mat white;
  double rms_log_residual = 0.0;  // of the blocks kept, natural log: 0.05 = 5 %
  double blocks_kept = 0.0;       // fraction of the blocks the fit rests on
};

// `targets[k]` (CV_32FC1 linear, dark frame removed) was lit by the lamp at
// `lamps_mm[k]`; `clipped[k]` (CV_8UC1, 255 = clipped) marks pixels that say
// nothing. Needs at least 3 lamps. Throws std::invalid_argument on bad input.
std::vector<EstimatedField> estimate_lamp_fields(const std::vector<cv::Mat>& targets,
                                                 const std::vector<cv::Mat>& clipped,
                                                 const std::vector<cv::Vec3d>& lamps_mm,
                                                 const cv::Matx33d& px_to_mm,
                                                 const FieldEstimateParams& params = {});

// Eq. 1 with an estimated white (`white`, CV_32FC1 linear) in place of a
// stored one: value = target * l_z / white, trusted where the white is
// positive and the target (linear, dark frame removed) not clipped.
CorrectedImage correct_with_field(const cv::Mat& target, const cv::Mat& clipped,
                                  const cv::Mat& white, const cv::Vec3d& lamp_mm,
                                  const cv::Matx33d& px_to_mm);

}  // namespace horizon::pipeline
