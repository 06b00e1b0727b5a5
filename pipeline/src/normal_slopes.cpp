#include "normal_slopes.hpp"

#include <cmath>
#include <numbers>

namespace horizon::pipeline::detail {
namespace {

// Photometric stereo's n_z is mostly noise on slopes steeper than 80 degrees,
// and one near-vertical normal would otherwise dominate the whole solve.
const double kMaxSlope = std::tan(80.0 * std::numbers::pi / 180.0);

void gradient_of(const cv::Vec3f& n, const cv::Matx22d& j, float& per_col, float& per_row,
                 float& weight) {
  per_col = per_row = weight = 0.0f;
  const double nx = n[0], ny = n[1], nz = n[2];
  const double lateral = std::sqrt(nx * nx + ny * ny);
  if (!std::isfinite(nx) || !std::isfinite(ny) || !std::isfinite(nz) || (nz <= 0 && lateral == 0))
    return;
  // A normal at or past the horizontal is a wall: the steepest slope allowed.
  double p = 0.0, q = 0.0;
  if (nz * kMaxSlope > lateral) {
    p = -nx / nz;
    q = -ny / nz;
  } else {
    p = -nx / lateral * kMaxSlope;
    q = -ny / lateral * kMaxSlope;
  }
  per_col = static_cast<float>(p * j(0, 0) + q * j(1, 0));
  per_row = static_cast<float>(p * j(0, 1) + q * j(1, 1));
  weight = 1.0f;
}

}  // namespace

PixelGradients pixel_gradients(const cv::Mat& normals, const cv::Mat& valid, const cv::Matx22d& j) {
  PixelGradients g{cv::Mat(normals.size(), CV_32FC1), cv::Mat(normals.size(), CV_32FC1),
                   cv::Mat(normals.size(), CV_32FC1)};
  cv::parallel_for_(cv::Range(0, normals.rows), [&](const cv::Range& rows) {
    for (int r = rows.start; r < rows.end; ++r) {
      const auto* n = normals.ptr<cv::Vec3f>(r);
      const uchar* ok = valid.empty() ? nullptr : valid.ptr<uchar>(r);
      auto* gc = g.per_col.ptr<float>(r);
      auto* gr = g.per_row.ptr<float>(r);
      auto* w = g.weight.ptr<float>(r);
      for (int c = 0; c < normals.cols; ++c) {
        gradient_of(n[c], j, gc[c], gr[c], w[c]);
        if (ok != nullptr && ok[c] == 0)
          gc[c] = gr[c] = w[c] = 0.0f;
      }
    }
  });
  return g;
}

}  // namespace horizon::pipeline::detail
