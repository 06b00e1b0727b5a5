#pragma once

// Step 1b of DESIGN.md, the paper's eq. 1: each target image is multiplied by
// ((L - P) . z) / (I_ref(P) |L - P|), using that lamp's white reference, so a
// flat white surface gives rho * n . l = l_z and the lamp's fall-off, its
// intensity and the camera's vignetting cancel.

#include <opencv2/core.hpp>

#include "horizon/pipeline/linearise.hpp"

namespace horizon::pipeline {

struct ReferenceParams {
  // A reference pixel darker than this fraction of the reference's median is
  // not trusted (outside the lamp's cone, a smudge, the edge of the white card).
  double min_reference_fraction = 0.1;
};

struct CorrectedImage {
  cv::Mat value;  // CV_32FC1: albedo * (n . l), 1.0 * l_z on the white reference
  cv::Mat valid;  // CV_8UC1, 255 where the reference is trusted and neither image clipped
};

// `dark` is the linearised dark frame (CV_32FC1) or empty; it is subtracted
// from both the target and the reference before the ratio.
CorrectedImage correct_with_reference(const LinearImage& target, const LinearImage& white,
                                      const cv::Mat& dark, const cv::Vec3d& lamp_mm,
                                      const cv::Matx33d& px_to_mm,
                                      const ReferenceParams& params = {});

// Median of the (dark-subtracted) reference, the level the trust limit is relative to.
double reference_level(const cv::Mat& white_value, const cv::Mat& dark);

}  // namespace horizon::pipeline
