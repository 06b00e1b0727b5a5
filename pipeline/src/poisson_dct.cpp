#include "poisson_dct.hpp"

#include <cmath>
#include <numbers>
#include <vector>

namespace horizon::pipeline::detail {
namespace {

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

}  // namespace

// The spectrum is kept transposed between the two passes, which saves two
// transposes.
void solve_poisson_neumann(cv::Mat& div, double screen) {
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
            col_freq[static_cast<std::size_t>(l)] + row_freq[static_cast<std::size_t>(k)] - screen;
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

}  // namespace horizon::pipeline::detail
