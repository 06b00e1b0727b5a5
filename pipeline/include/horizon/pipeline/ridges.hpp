#pragma once

// Step 5 of DESIGN.md: ridges, the points that cast the shadows, with their
// heights. A boundary pixel of a shadow region (one holding cast shadow) is a
// ridge candidate when the pixels one and two steps toward the lamp are lit;
// an aperture test rejects boundaries running nearly parallel to the light.
// The height follows from the shadow's length away from the lamp: the ridge
// point, the true lamp position and the shadow's far end are collinear.

#include <opencv2/core.hpp>

#include "horizon/pipeline/shadows.hpp"

namespace horizon::pipeline {

struct RidgeParams {
  // Aperture test: rays at +-beta from the direction away from the lamp must
  // stay in shadow for min(cutoff, the shadow's own length) pixels.
  double aperture_beta_deg = 25.0;
  double aperture_cutoff_px = 4.0;
  // A shadow that runs out of the image or into unknown pixels has no far end.
  double max_shadow_length_px = 2000.0;
  // Rejected boundary pixels with ridge pixels on both sides within this
  // distance along the boundary are linked into the ridge.
  int link_gap_px = 2;
  // Heights are averaged over ridge pixels of the same ridge within this
  // radius. 1 px (the ridge's neighbours) measured better at novel lights on
  // every preset than 3 px, which flattens corners and peaks.
  double smoothing_radius_px = 1.0;
};

struct LampRidges {
  cv::Mat ridge;       // CV_8UC1 255 = ridge pixel
  cv::Mat height_mm;   // CV_32FC1 ridge height above the shadow's far end; 0 off ridges
  cv::Mat point_mm;    // CV_32FC2 world (x, y) of the occluding point (the shadow's edge)
  cv::Mat end_px;      // CV_32FC2 pixel (col, row) of the shadow's far end the height is above
  int candidates = 0;  // boundary pixels tested
  int accepted = 0;    // ridge pixels, linked ones included
};

LampRidges find_ridges(const LampShadows& shadows, const cv::Vec3d& lamp_mm,
                       const cv::Matx33d& px_to_mm, const RidgeParams& params = {});

}  // namespace horizon::pipeline
