#include "horizon/pipeline/estimated_field.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "lamp_rows.hpp"

namespace horizon::pipeline {
namespace {

// Distances in units of this, so the fields stay near the images' own scale
// (the standard bench's lamps stand 700 mm from the target centre).
constexpr double kUnitDistanceMm = 700.0;
constexpr float kMissing = std::numeric_limits<float>::quiet_NaN();

// Per pixel of a row: r^2 / l_z, what turns a level Lambertian pixel's value
// t = albedo * F * l_z / r^2 into albedo * F (F the lamp's field). The
// buffers are a caller's, reused from row to row.
struct RowFlatFactors {
  explicit RowFlatFactors(int cols) : x(static_cast<size_t>(cols)), y(x.size()), factor(x.size()) {}
  void compute(const cv::Vec3d& lamp_mm, const cv::Matx33d& px_to_mm, int row) {
    const int cols = static_cast<int>(x.size());
    detail::row_world_positions(px_to_mm, row, 0, cols, x.data(), y.data());
    const double unit2 = kUnitDistanceMm * kUnitDistanceMm;
    for (int col = 0; col < cols; ++col) {
      const double dx = lamp_mm[0] - x[col], dy = lamp_mm[1] - y[col], dz = lamp_mm[2];
      const double r2 = dx * dx + dy * dy + dz * dz;
      factor[col] = static_cast<float>(r2 / unit2 / (dz / std::sqrt(r2)));
    }
  }
  std::vector<float> x, y, factor;
};

struct BlockGrid {
  int size = 1;  // pixels per block side
  int cols = 0;  // blocks across
  int rows = 0;  // blocks down
  cv::Size image;

  BlockGrid(cv::Size image_size, int blocks_across)
      : size(std::max(1, image_size.width / std::max(1, blocks_across))),
        cols((image_size.width + size - 1) / size),
        rows((image_size.height + size - 1) / size),
        image(image_size) {}
  int count() const { return cols * rows; }
  // Pixels in block b (those at the right and bottom edges may be cut short).
  size_t pixels(int b) const {
    const int bx = b % cols, by = b / cols;
    const int w = std::min(size, image.width - bx * size),
              h = std::min(size, image.height - by * size);
    return static_cast<size_t>(w) * static_cast<size_t>(h);
  }
  // A block's centre in coordinates of about [-1, 1] across the image.
  cv::Point2d centre(int b) const {
    const int bx = b % cols, by = b / cols;
    const double x = std::min((bx + 0.5) * size, image.width - 0.5);
    const double y = std::min((by + 0.5) * size, image.height - 0.5);
    return normalised(x, y);
  }
  cv::Point2d normalised(double col, double row) const {
    const double half = 0.5 * std::max(image.width, image.height);
    return {(col - 0.5 * image.width) / half, (row - 0.5 * image.height) / half};
  }
};

// The median of albedo * F over each block's unclipped pixels (NaN where
// fewer than half of its pixels are usable).
std::vector<float> block_medians(const cv::Mat& target, const cv::Mat& clipped,
                                 const cv::Vec3d& lamp_mm, const cv::Matx33d& px_to_mm,
                                 const BlockGrid& grid) {
  std::vector<std::vector<float>> values(static_cast<size_t>(grid.count()));
  RowFlatFactors flat(target.cols);
  const std::vector<float>& factor = flat.factor;
  for (int row = 0; row < target.rows; ++row) {
    flat.compute(lamp_mm, px_to_mm, row);
    const float* t = target.ptr<float>(row);
    const uchar* c = clipped.ptr<uchar>(row);
    std::vector<float>* line = &values[static_cast<size_t>((row / grid.size) * grid.cols)];
    for (int col = 0; col < target.cols; ++col) {
      if (c[col] == 0)
        line[col / grid.size].push_back(t[col] * factor[col]);
    }
  }
  std::vector<float> medians(values.size(), kMissing);
  for (size_t b = 0; b < values.size(); ++b) {
    std::vector<float>& v = values[b];
    if (v.empty() || 2 * v.size() < grid.pixels(static_cast<int>(b)))
      continue;
    auto middle = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
    std::nth_element(v.begin(), middle, v.end());
    if (*middle > 0.0f)
      medians[b] = *middle;
  }
  return medians;
}

// x^i y^j for i + j <= degree, in a fixed order.
void monomials(cv::Point2d p, int degree, double* out) {
  int n = 0;
  for (int i = 0; i <= degree; ++i) {
    for (int j = 0; j + i <= degree; ++j)
      out[n++] = std::pow(p.x, i) * std::pow(p.y, j);
  }
}

int term_count(int degree) {
  return (degree + 1) * (degree + 2) / 2;
}

double median_of(std::vector<double> v) {
  if (v.empty())
    return 0.0;
  auto middle = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), middle, v.end());
  return *middle;
}

struct LogFit {
  std::vector<double> coefficients;
  double rms = 0.0;
  double kept = 0.0;
};

// A robust least-squares fit of log_value (NaN = missing) over the blocks:
// fit, keep the blocks within trim_sigmas robust deviations, fit again.
LogFit fit_log_field(const std::vector<double>& log_value, const BlockGrid& grid,
                     const FieldEstimateParams& params) {
  const int terms = term_count(params.polynomial_degree);
  cv::Mat design(grid.count(), terms, CV_64F);
  for (int b = 0; b < grid.count(); ++b)
    monomials(grid.centre(b), params.polynomial_degree, design.ptr<double>(b));
  std::vector<bool> keep(log_value.size());
  for (size_t b = 0; b < keep.size(); ++b)
    keep[b] = std::isfinite(log_value[b]);
  LogFit fit;
  fit.coefficients.assign(static_cast<size_t>(terms), 0.0);
  for (int round = 0; round < std::max(1, params.rounds); ++round) {
    std::vector<int> rows;
    for (size_t b = 0; b < keep.size(); ++b) {
      if (keep[b])
        rows.push_back(static_cast<int>(b));
    }
    if (static_cast<int>(rows.size()) < 2 * terms) {
      throw std::invalid_argument(
          "too little of the image looks like lit, level ground to estimate the lamp's field");
    }
    cv::Mat a(static_cast<int>(rows.size()), terms, CV_64F), y(a.rows, 1, CV_64F);
    for (int r = 0; r < a.rows; ++r) {
      design.row(rows[static_cast<size_t>(r)]).copyTo(a.row(r));
      y.at<double>(r) = log_value[static_cast<size_t>(rows[static_cast<size_t>(r)])];
    }
    cv::Mat c;
    cv::solve(a, y, c, cv::DECOMP_SVD);
    fit.coefficients.assign(c.begin<double>(), c.end<double>());
    std::vector<double> residual(log_value.size(), 0.0), kept_abs;
    for (size_t b = 0; b < log_value.size(); ++b) {
      if (!std::isfinite(log_value[b]))
        continue;
      const cv::Mat predicted = design.row(static_cast<int>(b)) * c;
      residual[b] = log_value[b] - predicted.at<double>(0);
      if (keep[b])
        kept_abs.push_back(std::abs(residual[b]));
    }
    // A floor of 1 %: on a perfectly uniform field the MAD is only noise.
    const double sigma = std::max(1.4826 * median_of(kept_abs), 0.01);
    double sum = 0.0;
    int kept = 0;
    for (size_t b = 0; b < log_value.size(); ++b) {
      keep[b] = std::isfinite(log_value[b]) && std::abs(residual[b]) <= params.trim_sigmas * sigma;
      if (keep[b]) {
        sum += residual[b] * residual[b];
        ++kept;
      }
    }
    fit.rms = kept > 0 ? std::sqrt(sum / kept) : 0.0;
    fit.kept = static_cast<double>(kept) / static_cast<double>(grid.count());
  }
  return fit;
}

double evaluate(const std::vector<double>& coefficients, int degree, cv::Point2d p) {
  std::vector<double> m(coefficients.size());
  monomials(p, degree, m.data());
  double sum = 0.0;
  for (size_t i = 0; i < m.size(); ++i)
    sum += coefficients[i] * m[i];
  return sum;
}

// Per block, the albedo the lamps agree on: the median over lamps of
// (albedo * F_k) / F_k, so shadows and highlights under a few lamps do not move it.
std::vector<double> block_albedo(const std::vector<std::vector<float>>& medians,
                                 const std::vector<std::vector<double>>& log_field) {
  std::vector<double> albedo(medians.front().size(), kMissing);
  for (size_t b = 0; b < albedo.size(); ++b) {
    std::vector<double> per_lamp;
    for (size_t k = 0; k < medians.size(); ++k) {
      if (std::isfinite(medians[k][b]))
        per_lamp.push_back(std::log(medians[k][b]) - log_field[k][b]);
    }
    if (2 * per_lamp.size() > medians.size())
      albedo[b] = median_of(per_lamp);  // log albedo
  }
  return albedo;
}

// The white a card of albedo 1 shows: F * l_z / r^2, per pixel, with the
// field's log lowered by log_scale (the common scale the albedo gets).
cv::Mat white_image(const LogFit& fit, double log_scale, int degree, const cv::Vec3d& lamp_mm,
                    const cv::Matx33d& px_to_mm, const BlockGrid& grid) {
  cv::Mat white(grid.image, CV_32FC1);
  cv::parallel_for_(cv::Range(0, grid.image.height), [&](const cv::Range& rows) {
    RowFlatFactors flat(grid.image.width);
    std::vector<double> in_x(static_cast<size_t>(degree) + 1);
    for (int row = rows.start; row < rows.end; ++row) {
      flat.compute(lamp_mm, px_to_mm, row);
      // Along a row y is fixed: the polynomial is one in x, evaluated by
      // Horner's rule per pixel (monomials' order: x^i y^j, j inner).
      const double y = grid.normalised(0.0, row).y;
      for (int i = 0, n = 0; i <= degree; ++i) {
        double sum = 0.0, y_power = 1.0;
        for (int j = 0; j + i <= degree; ++j, ++n, y_power *= y)
          sum += fit.coefficients[static_cast<size_t>(n)] * y_power;
        in_x[static_cast<size_t>(i)] = sum;
      }
      float* w = white.ptr<float>(row);
      for (int col = 0; col < grid.image.width; ++col) {
        const double x = grid.normalised(col, row).x;
        double log_f = 0.0;
        for (int i = degree; i >= 0; --i)
          log_f = log_f * x + in_x[static_cast<size_t>(i)];
        w[col] = static_cast<float>(std::exp(log_f - log_scale) / flat.factor[col]);
      }
    }
  });
  return white;
}

void check_inputs(const std::vector<cv::Mat>& targets, const std::vector<cv::Mat>& clipped,
                  const std::vector<cv::Vec3d>& lamps_mm) {
  if (targets.size() < 3 || targets.size() != clipped.size() || targets.size() != lamps_mm.size())
    throw std::invalid_argument("estimating the lamps' fields needs 3 or more lamps");
  for (size_t k = 0; k < targets.size(); ++k) {
    if (targets[k].type() != CV_32FC1 || clipped[k].type() != CV_8UC1 ||
        targets[k].size() != targets.front().size() || clipped[k].size() != targets[k].size())
      throw std::invalid_argument("estimating the lamps' fields needs linear images of one size");
  }
}

}  // namespace

std::vector<EstimatedField> estimate_lamp_fields(const std::vector<cv::Mat>& targets,
                                                 const std::vector<cv::Mat>& clipped,
                                                 const std::vector<cv::Vec3d>& lamps_mm,
                                                 const cv::Matx33d& px_to_mm,
                                                 const FieldEstimateParams& params) {
  check_inputs(targets, clipped, lamps_mm);
  const BlockGrid grid(targets.front().size(), params.blocks_across);
  const size_t lamps = targets.size();
  std::vector<std::vector<float>> medians(lamps);
  cv::parallel_for_(cv::Range(0, static_cast<int>(lamps)), [&](const cv::Range& range) {
    for (int k = range.start; k < range.end; ++k) {
      const auto i = static_cast<size_t>(k);
      medians[i] = block_medians(targets[i], clipped[i], lamps_mm[i], px_to_mm, grid);
    }
  });
  // Start from a uniform field per lamp (its median), then alternate: the
  // albedo the lamps agree on, each lamp's field fitted to what is left.
  std::vector<std::vector<double>> log_field(lamps);
  for (size_t k = 0; k < lamps; ++k) {
    std::vector<double> finite;
    for (float m : medians[k]) {
      if (std::isfinite(m))
        finite.push_back(std::log(m));
    }
    log_field[k].assign(medians[k].size(), median_of(finite));
  }
  std::vector<LogFit> fits(lamps);
  for (int pass = 0; pass < 3; ++pass) {
    const std::vector<double> log_albedo = block_albedo(medians, log_field);
    for (size_t k = 0; k < lamps; ++k) {
      std::vector<double> log_rest(medians[k].size(), kMissing);
      for (size_t b = 0; b < log_rest.size(); ++b) {
        if (std::isfinite(medians[k][b]) && std::isfinite(log_albedo[b]))
          log_rest[b] = std::log(medians[k][b]) - log_albedo[b];
      }
      fits[k] = fit_log_field(log_rest, grid, params);
      for (int b = 0; b < grid.count(); ++b) {
        log_field[k][static_cast<size_t>(b)] =
            evaluate(fits[k].coefficients, params.polynomial_degree, grid.centre(b));
      }
    }
  }
  // The common scale: the median block's albedo becomes median_albedo.
  std::vector<double> finite_albedo;
  for (double a : block_albedo(medians, log_field)) {
    if (std::isfinite(a))
      finite_albedo.push_back(a);
  }
  const double log_scale = std::log(params.median_albedo) - median_of(finite_albedo);
  std::vector<EstimatedField> fields(lamps);
  for (size_t k = 0; k < lamps; ++k) {
    fields[k].white =
        white_image(fits[k], log_scale, params.polynomial_degree, lamps_mm[k], px_to_mm, grid);
    fields[k].rms_log_residual = fits[k].rms;
    fields[k].blocks_kept = fits[k].kept;
  }
  return fields;
}

CorrectedImage correct_with_field(const cv::Mat& target, const cv::Mat& clipped,
                                  const cv::Mat& white, const cv::Vec3d& lamp_mm,
                                  const cv::Matx33d& px_to_mm) {
  if (target.type() != CV_32FC1 || white.type() != CV_32FC1 || target.size() != white.size() ||
      clipped.size() != target.size() || clipped.type() != CV_8UC1)
    throw std::invalid_argument("target, clipped mask and estimated white differ in size or type");
  CorrectedImage out{cv::Mat(target.size(), CV_32FC1), cv::Mat(target.size(), CV_8UC1)};
  cv::parallel_for_(cv::Range(0, target.rows), [&](const cv::Range& rows) {
    std::vector<float> x(static_cast<size_t>(target.cols)), y(x.size()), lz(x.size());
    for (int row = rows.start; row < rows.end; ++row) {
      detail::row_world_positions(px_to_mm, row, 0, target.cols, x.data(), y.data());
      detail::row_lamp_cosines(lamp_mm, x.data(), y.data(), target.cols, lz.data());
      const float* t = target.ptr<float>(row);
      const float* w = white.ptr<float>(row);
      const uchar* c = clipped.ptr<uchar>(row);
      float* value = out.value.ptr<float>(row);
      uchar* valid = out.valid.ptr<uchar>(row);
      for (int col = 0; col < target.cols; ++col) {
        const bool trusted = c[col] == 0 && w[col] > 0.0f;
        value[col] = trusted ? std::max(t[col], 0.0f) * lz[col] / w[col] : 0.0f;
        valid[col] = trusted ? 255 : 0;
      }
    }
  });
  return out;
}

}  // namespace horizon::pipeline
