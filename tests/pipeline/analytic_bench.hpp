#pragma once

// Closed-form renderings for the pipeline's unit tests: a spherical bump on a
// plane with a printed albedo pattern, under the eight positional lamps, with
// no cast shadows and no noise, so the expected normals and albedo are exact.
// (The simulated bench in drivers/sim is the physical model used for the
// accuracy figures; this is only for pinning down the algebra.)

#include <opencv2/core.hpp>
#include <vector>

#include "horizon/pipeline/io/session.hpp"
#include "horizon/pipeline/linearise.hpp"

namespace horizon::pipeline::testing {

std::vector<cv::Vec3d> standard_lamps();

// 0.1 mm per pixel, origin at the image centre, y up.
cv::Matx33d test_homography(cv::Size size);

struct AnalyticScene {
  cv::Mat normals;  // CV_32FC3
  cv::Mat albedo;   // CV_32FC1
};

// A spherical cap (radius 6 mm, 3 mm tall) on a plane whose albedo alternates
// between 0.3 and 0.8 in 2 mm squares.
AnalyticScene bump_scene(cv::Size size, const cv::Matx33d& px_to_mm);
AnalyticScene flat_white_scene(cv::Size size);

// Linear image of the scene under one lamp (inverse square x cosine).
LinearImage render(const AnalyticScene& scene, const cv::Vec3d& lamp, const cv::Matx33d& px_to_mm);

// A complete in-memory session of the bump scene: 16-bit linear images with an
// explicit homography (so no checkerboard is needed), no dark frame.
Session bump_session(cv::Size size);

double angle_deg(const cv::Vec3f& a, const cv::Vec3f& b);

}  // namespace horizon::pipeline::testing
