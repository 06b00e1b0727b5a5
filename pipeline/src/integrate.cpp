#include "horizon/pipeline/integrate.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "normal_slopes.hpp"
#include "plane_jacobian.hpp"
#include "poisson_dct.hpp"

namespace horizon::pipeline {
namespace {

using detail::edge;
using detail::PixelGradients;

// Row r of the divergence of the edge gradients on a padded grid of `padded`
// size. The padding extrudes the last row and column outward (their edges
// along the boundary repeat, edges across it are flat), so a surface that
// integrates exactly on the image still does on the padded grid.
void divergence_row(const PixelGradients& g, cv::Size padded, int r, float* div) {
  const int rows = g.per_col.rows, cols = g.per_col.cols;
  const int src = std::min(r, rows - 1);
  const float* gc = g.per_col.ptr<float>(src);
  const float* w = g.weight.ptr<float>(src);
  float previous = 0.0f;  // the edge to the left of column c
  for (int c = 0; c < padded.width; ++c) {
    const float right = c + 1 < cols ? edge(gc[c], gc[c + 1], w[c], w[c + 1]) : 0.0f;
    div[c] = right - previous;
    previous = right;
  }
  auto vertical = [&](int top, int c) {  // the edge between rows top and top + 1
    if (top < 0 || top + 1 >= rows)
      return 0.0f;
    const int cc = std::min(c, cols - 1);
    return edge(g.per_row.at<float>(top, cc), g.per_row.at<float>(top + 1, cc),
                g.weight.at<float>(top, cc), g.weight.at<float>(top + 1, cc));
  };
  for (int c = 0; c < padded.width; ++c)
    div[c] += vertical(r, c) - vertical(r - 1, c);
}

cv::Mat divergence(const PixelGradients& g, cv::Size padded) {
  cv::Mat div(padded, CV_32FC1);
  cv::parallel_for_(cv::Range(0, padded.height), [&](const cv::Range& rows) {
    for (int r = rows.start; r < rows.end; ++r)
      divergence_row(g, padded, r, div.ptr<float>(r));
  });
  return div;
}

}  // namespace

cv::Mat integrate_normals(const cv::Mat& normals, const cv::Mat& valid,
                          const cv::Matx33d& px_to_mm) {
  if (normals.type() != CV_32FC3 || normals.empty())
    throw std::invalid_argument("integrate_normals needs a non-empty CV_32FC3 normal map");
  if (!valid.empty() && (valid.type() != CV_8UC1 || valid.size() != normals.size()))
    throw std::invalid_argument("integrate_normals: the mask must be CV_8UC1, the normals' size");
  const cv::Matx22d j = detail::centre_jacobian(px_to_mm, normals.size());
  const PixelGradients g = detail::pixel_gradients(normals, valid, j);
  cv::Mat div =
      divergence(g, {detail::even_fast_size(normals.cols), detail::even_fast_size(normals.rows)});
  detail::solve_poisson_neumann(div, 0.0);
  cv::Mat height = div(cv::Rect(0, 0, normals.cols, normals.rows)).clone();
  height -= cv::mean(height)[0];
  return height;
}

}  // namespace horizon::pipeline
