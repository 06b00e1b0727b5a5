#pragma once

// The alternative the paper argues against, as a baseline for `horizon eval`:
// integrate the estimated normals into a height field, then take exact
// horizons from it.

#include <array>
#include <opencv2/core.hpp>

namespace horizon::pipeline {

// Height (mm, up to a constant: mean 0 over the image) whose gradient best
// matches the normals' (dh/dx, dh/dy) = (-n_x/n_z, -n_y/n_z), least squares.
// `normals` is CV_32FC3 (world frame), `valid` CV_8UC1 (255 = a normal; other
// pixels get a flat gradient). The pixel grid's world axes and scale come from
// the homography's Jacobian at the image centre (a camera looking down sees
// the plane almost affinely).
cv::Mat integrate_normals(const cv::Mat& normals, const cv::Mat& valid,
                          const cv::Matx33d& px_to_mm);

// Exact horizon elevations (degrees, 0..90) of a height field (mm, CV_32FC1,
// on the pixel grid) toward each standard azimuth (N, NE, ... NW), by sweeps
// along lines: cost proportional to pixels x directions.
std::array<cv::Mat, 8> horizons_from_heights(const cv::Mat& height_mm, const cv::Matx33d& px_to_mm);

}  // namespace horizon::pipeline
