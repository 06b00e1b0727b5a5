#pragma once

#include <opencv2/core.hpp>

namespace horizon::sim::detail {

// tan of the exact horizon elevation at every cell of a height grid toward one
// of the eight compass directions (col step dc, row step dr, each -1, 0 or 1),
// clamped at 0. Each line of cells along the direction is swept once from its
// far end, keeping the upper convex hull of the cells ahead, so the whole grid
// costs O(cells) and every cell ahead is taken into account (not a bounded march).
cv::Mat horizon_tan_grid(const cv::Mat& height_mm, double cell_mm, int dc, int dr);

}  // namespace horizon::sim::detail
