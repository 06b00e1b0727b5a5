#pragma once

// Hand-made shadows for the ridge and horizon tests: a wall along an image
// row, its cast shadow computed exactly for a lamp, on a 0.1 mm/px grid.

#include <opencv2/core.hpp>

#include "horizon/pipeline/shadows.hpp"

namespace horizon::pipeline::testing {

inline const cv::Size kRidgeSize(320, 240);
inline constexpr int kWallRow = 79;        // the wall's top edge lies between rows 79 and 80
inline constexpr int kWallFirstCol = 100;  // the wall spans columns [100, 220)
inline constexpr int kWallEndCol = 220;

cv::Matx33d ridge_homography();

// No shadow anywhere: every pixel lit and known.
LampShadows lit_everywhere();

// The cast shadow of a thin wall `height_mm` tall whose top edge runs along
// y of the boundary between rows kWallRow and kWallRow + 1, under `lamp_mm`.
LampShadows wall_shadow(const cv::Vec3d& lamp_mm, double height_mm);

}  // namespace horizon::pipeline::testing
