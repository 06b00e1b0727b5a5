#pragma once

// World positions and lamp directions for a run of pixels along one row, in
// branch-free loops over arrays that GCC vectorises (the files including this
// are built with -O3 -fno-math-errno, pipeline/CMakeLists.txt). Each value is
// computed by the same operations in the same order as pixel_to_world and
// lamp_ray (geometry.hpp), so the results are the same floats: only more
// pixels are done at once.

#include <cmath>
#include <opencv2/core.hpp>

namespace horizon::pipeline::detail {

// World (x, y) of pixels (col0 + i, row), i < count, as floats of the
// double-precision homography.
inline void row_world_positions(const cv::Matx33d& h, int row, int col0, int count, float* x_mm,
                                float* y_mm) {
  const double h00 = h(0, 0), h01 = h(0, 1), h02 = h(0, 2);
  const double h10 = h(1, 0), h11 = h(1, 1), h12 = h(1, 2);
  const double h20 = h(2, 0), h21 = h(2, 1), h22 = h(2, 2);
  const double r = row;
  for (int i = 0; i < count; ++i) {
    const double c = static_cast<double>(col0 + i);
    const double w = h20 * c + h21 * r + h22;
    x_mm[i] = static_cast<float>((h00 * c + h01 * r + h02) / w);
    y_mm[i] = static_cast<float>((h10 * c + h11 * r + h12) / w);
  }
}

// The z component of the unit direction from each world point to the lamp
// (the cosine at the target plane, eq. 1), as lamp_ray computes it.
inline void row_lamp_cosines(const cv::Vec3d& lamp_mm, const float* x_mm, const float* y_mm,
                             int count, float* lz) {
  const float lamp_x = static_cast<float>(lamp_mm[0]);
  const float lamp_y = static_cast<float>(lamp_mm[1]);
  const float dz = static_cast<float>(lamp_mm[2]);
  for (int i = 0; i < count; ++i) {
    const float dx = lamp_x - x_mm[i];
    const float dy = lamp_y - y_mm[i];
    lz[i] = dz / std::sqrt(dx * dx + dy * dy + dz * dz);
  }
}

}  // namespace horizon::pipeline::detail
