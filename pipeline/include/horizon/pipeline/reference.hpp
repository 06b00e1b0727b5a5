#pragma once

// Step 1 of DESIGN.md, the paper's eq. 1: each target image is multiplied by
// ((L - P) . z) / (I_ref(P) |L - P|), using that lamp's white reference, so a
// flat white surface gives rho * n . l = l_z and the lamp's fall-off, its
// intensity and the camera's vignetting cancel. Linearisation, the black
// level and the dark frame are applied in the same pass.

#include <opencv2/core.hpp>

#include "horizon/pipeline/io/session.hpp"
#include "horizon/pipeline/linearise.hpp"

namespace horizon::pipeline {

struct ReferenceParams {
  // A reference pixel darker than this fraction of the reference's median is
  // not trusted (outside the lamp's cone, a smudge, the edge of the white card).
  double min_reference_fraction = 0.1;
};

struct CorrectedImage {
  cv::Mat value;  // CV_32FC1: albedo * (n . l); l_z on the white reference itself
  cv::Mat valid;  // CV_8UC1, 255 where the reference is trusted and neither image clipped
};

// One lamp's images as stored (CV_8UC1 or CV_16UC1, same size and depth).
struct LampImages {
  const cv::Mat& target;
  const cv::Mat& white;
};

// `dark_linear` is the linearised dark frame (CV_32FC1) or empty; it is
// subtracted from both the target and the reference before the ratio.
// Throws std::invalid_argument on mismatched images or a black reference.
CorrectedImage correct_with_reference(const LampImages& images, const cv::Mat& dark_linear,
                                      const SessionCamera& camera, const cv::Vec3d& lamp_mm,
                                      const cv::Matx33d& px_to_mm,
                                      const ReferenceParams& params = {},
                                      const LinearisationParams& linearisation = {});

}  // namespace horizon::pipeline
