#include "horizon/pipeline/integrate.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "plane_jacobian.hpp"

namespace horizon::pipeline {
namespace {

// Photometric stereo's n_z is mostly noise on slopes steeper than 80 degrees,
// and one near-vertical normal would otherwise dominate the whole solve.
const double kMaxSlope = std::tan(80.0 * std::numbers::pi / 180.0);

// Height change (mm) per column step and per row step, with the weight 1 where
// the normal is trusted, 0 (and a zero gradient) elsewhere.
struct PixelGradients {
  cv::Mat per_col, per_row;  // CV_32FC1
  cv::Mat weight;            // CV_32FC1
};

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

// The gradient on the edge between two pixels: their mean where both are
// trusted, the trusted one's where only one is, flat where neither is.
float edge(float ga, float gb, float wa, float wb) {
  return (ga + gb) / std::max(wa + wb, 1.0f);
}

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

// cv::dct transforms whole 2-D arrays on one thread and only at even sizes;
// rows in stripes and transposes in between use every core.
void dct_rows(const cv::Mat& src, cv::Mat& dst, int flags) {
  dst.create(src.size(), src.type());
  cv::parallel_for_(cv::Range(0, src.rows), [&](const cv::Range& rows) {
    cv::Mat out = dst.rowRange(rows.start, rows.end);
    cv::dct(src.rowRange(rows.start, rows.end), out, flags | cv::DCT_ROWS);
  });
}

void transpose_parallel(const cv::Mat& src, cv::Mat& dst) {
  dst.create(src.cols, src.rows, src.type());
  cv::parallel_for_(cv::Range(0, src.rows), [&](const cv::Range& rows) {
    cv::Mat out = dst.colRange(rows.start, rows.end);
    cv::transpose(src.rowRange(rows.start, rows.end), out);
  });
}

// Eigenvalues of the 1-D Neumann Laplacian on the DCT-II basis.
std::vector<double> laplacian_eigenvalues(int n) {
  std::vector<double> lambda(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k)
    lambda[static_cast<std::size_t>(k)] = 2.0 * std::cos(std::numbers::pi * k / n) - 2.0;
  return lambda;
}

// Solves laplacian(h) = div with Neumann boundaries, in place: `div` becomes h.
// The spectrum is kept transposed between the two passes, which saves two
// transposes; the constant term is dropped (mean 0).
void solve_poisson_neumann(cv::Mat& div) {
  cv::Mat t;
  dct_rows(div, div, 0);
  transpose_parallel(div, t);
  dct_rows(t, t, 0);  // the spectrum, indexed (column frequency, row frequency)
  const std::vector<double> col_freq = laplacian_eigenvalues(t.rows);
  const std::vector<double> row_freq = laplacian_eigenvalues(t.cols);
  cv::parallel_for_(cv::Range(0, t.rows), [&](const cv::Range& range) {
    for (int l = range.start; l < range.end; ++l) {
      auto* s = t.ptr<float>(l);
      for (int k = 0; k < t.cols; ++k) {
        const double lambda =
            col_freq[static_cast<std::size_t>(l)] + row_freq[static_cast<std::size_t>(k)];
        s[k] = lambda == 0.0 ? 0.0f : static_cast<float>(s[k] / lambda);
      }
    }
  });
  dct_rows(t, t, cv::DCT_INVERSE);
  transpose_parallel(t, div);
  dct_rows(div, div, cv::DCT_INVERSE);
}

int even_fast_size(int n) {
  return 2 * cv::getOptimalDFTSize((n + 1) / 2);
}

}  // namespace

cv::Mat integrate_normals(const cv::Mat& normals, const cv::Mat& valid,
                          const cv::Matx33d& px_to_mm) {
  if (normals.type() != CV_32FC3 || normals.empty())
    throw std::invalid_argument("integrate_normals needs a non-empty CV_32FC3 normal map");
  if (!valid.empty() && (valid.type() != CV_8UC1 || valid.size() != normals.size()))
    throw std::invalid_argument("integrate_normals: the mask must be CV_8UC1, the normals' size");
  const cv::Matx22d j = detail::centre_jacobian(px_to_mm, normals.size());
  const PixelGradients g = pixel_gradients(normals, valid, j);
  cv::Mat div = divergence(g, {even_fast_size(normals.cols), even_fast_size(normals.rows)});
  solve_poisson_neumann(div);
  cv::Mat height = div(cv::Rect(0, 0, normals.cols, normals.rows)).clone();
  height -= cv::mean(height)[0];
  return height;
}

}  // namespace horizon::pipeline
