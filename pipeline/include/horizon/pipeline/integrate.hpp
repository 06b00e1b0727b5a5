#pragma once

// The alternative the paper argues against, as a baseline for `horizon eval`:
// integrate the estimated normals into a height field, then take exact
// horizons from it.

#include <array>
#include <opencv2/core.hpp>
#include <vector>

namespace horizon::pipeline {

// Height (mm, up to a constant: mean 0 over the image) whose gradient best
// matches the normals' (dh/dx, dh/dy) = (-n_x/n_z, -n_y/n_z), least squares
// with the natural (Neumann) boundary, solved by DCT. `normals` is CV_32FC3
// (world frame), `valid` CV_8UC1 (non-zero = a normal; other pixels and
// non-finite normals get a flat gradient) or empty (all valid). Slopes are
// clamped to tan 80 degrees. The pixel grid's world axes and scale come from
// the homography's Jacobian at the image centre (a camera looking down sees
// the plane almost affinely). Returns CV_32FC1 on the normals' grid. Throws
// std::invalid_argument on other types or sizes.
cv::Mat integrate_normals(const cv::Mat& normals, const cv::Mat& valid,
                          const cv::Matx33d& px_to_mm);

// Exact horizon elevations (degrees, 0..90) of a height field (mm, CV_32FC1,
// finite, on the pixel grid) toward each standard azimuth (N, NE, ... NW, index
// k = azimuth 45k): max over t > 0 of atan((h(P + t dir) - h(P)) / t), 0 where
// nothing rises ahead or the image ends. By sweeps along parallel pixel lines
// with an upper convex hull per line: cost proportional to pixels x
// directions. Exact on the grid's axes and diagonals; on a grid turned against
// the world axes the lines sample heights interpolated across them. Throws
// std::invalid_argument on another type.
std::array<cv::Mat, 8> horizons_from_heights(const cv::Mat& height_mm, const cv::Matx33d& px_to_mm);

// The same toward any azimuths (compass bearings, degrees), one map each in
// their order: exact where a sweep line runs through pixel centres, the
// heights interpolated between two pixels across it elsewhere.
std::vector<cv::Mat> horizons_from_heights(const cv::Mat& height_mm, const cv::Matx33d& px_to_mm,
                                           const std::vector<double>& azimuths_deg);

}  // namespace horizon::pipeline
