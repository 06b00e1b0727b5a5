#pragma once

// Closed-form renderings for the pipeline's unit tests: a spherical bump on a
// plane with a printed albedo pattern, under the eight positional lamps, with
// no cast shadows and no noise, so the expected normals and albedo are exact.
// (The simulated bench in drivers/sim is the physical model used for the
// accuracy figures; this is only for pinning down the algebra.)

#include <opencv2/core.hpp>
#include <vector>

#include "horizon/pipeline/io/session.hpp"

namespace horizon::pipeline::testing {

std::vector<cv::Vec3d> lamp_positions();

// Origin at the image centre, y up; 0.1 mm per pixel unless given.
cv::Matx33d test_homography(cv::Size size, double mm_per_px = 0.1);

struct AnalyticScene {
  cv::Mat normals;  // CV_32FC3
  cv::Mat albedo;   // CV_32FC1
};

// A spherical cap (radius 6 mm, 3 mm tall) on a plane whose albedo alternates
// between 0.3 and 0.8 in 2 mm squares.
AnalyticScene bump_scene(cv::Size size, const cv::Matx33d& px_to_mm);
AnalyticScene flat_white_scene(cv::Size size);

// The scene under one lamp (inverse square x cosine) as a linear 16-bit camera
// stores it; the white reference peaks near a third of full scale.
cv::Mat render(const AnalyticScene& scene, const cv::Vec3d& lamp, const cv::Matx33d& px_to_mm);

// A printed board (light squares 200, dark 40 of 255) as the camera sees it,
// 4x4 supersampled so edges are anti-aliased like a real image. `flipped`
// swaps the colours, which is how the board looks turned by 180 degrees.
cv::Mat render_checkerboard(const cv::Matx33d& px_to_mm, cv::Size size, int inner_cols,
                            int inner_rows, double square_mm, bool flipped = false);

// A complete in-memory session of the bump scene: 16-bit linear images with an
// explicit homography (so no checkerboard is needed), no dark frame. With
// `with_checkerboard`, the geometry comes from a rendered 9x6 board of 5 mm
// squares instead.
Session bump_session(cv::Size size, double mm_per_px = 0.1, bool with_checkerboard = false);

double angle_deg(const cv::Vec3f& a, const cv::Vec3f& b);

}  // namespace horizon::pipeline::testing
