#include "horizon/pipeline/normals.hpp"

#include <array>
#include <cmath>
#include <stdexcept>

#include "horizon/pipeline/geometry.hpp"

namespace horizon::pipeline {
namespace {

constexpr int kMaxLamps = 8;

struct PixelSamples {
  int count = 0;
  std::array<cv::Vec3f, kMaxLamps> direction;
  std::array<float, kMaxLamps> value;
  std::array<bool, kMaxLamps> usable;
};

// A symmetric 3x3 matrix by its six distinct entries.
struct Sym3 {
  float xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0;

  cv::Vec3f operator*(const cv::Vec3f& v) const {
    return {xx * v[0] + xy * v[1] + xz * v[2], xy * v[0] + yy * v[1] + yz * v[2],
            xz * v[0] + yz * v[1] + zz * v[2]};
  }
};

struct Fit {
  cv::Vec3f g;  // albedo * normal
  Sym3 a_inv;   // inverse of the normal-equation matrix, for leave-one-out predictions
  bool ok = false;
};

// The inverse by cofactors; nullopt-like `ok = false` when near singular
// (the used lamps' directions nearly coplanar).
bool invert(const Sym3& a, Sym3& inv) {
  const float c_xx = a.yy * a.zz - a.yz * a.yz;
  const float c_xy = a.xz * a.yz - a.xy * a.zz;
  const float c_xz = a.xy * a.yz - a.xz * a.yy;
  const float det = a.xx * c_xx + a.xy * c_xy + a.xz * c_xz;
  if (std::abs(det) < 1e-6f)
    return false;
  const float r = 1.0f / det;
  inv = {c_xx * r,
         c_xy * r,
         c_xz * r,
         (a.xx * a.zz - a.xz * a.xz) * r,
         (a.xz * a.xy - a.xx * a.yz) * r,
         (a.xx * a.yy - a.xy * a.xy) * r};
  return true;
}

// Least squares of l_k . g = I_k over the used lamps, through the 3x3 normal
// equations; allocation-free.
Fit solve(const PixelSamples& s, const std::array<bool, kMaxLamps>& used) {
  Sym3 a;
  cv::Vec3f b;
  for (int k = 0; k < s.count; ++k) {
    if (!used[k])
      continue;
    const cv::Vec3f& l = s.direction[k];
    a.xx += l[0] * l[0];
    a.xy += l[0] * l[1];
    a.xz += l[0] * l[2];
    a.yy += l[1] * l[1];
    a.yz += l[1] * l[2];
    a.zz += l[2] * l[2];
    b += l * s.value[k];
  }
  Fit fit;
  if (!invert(a, fit.a_inv))
    return fit;
  fit.g = fit.a_inv * b;
  fit.ok = fit.g[2] > 0.0f;
  return fit;
}

// The used lamp that most contradicts the fit, or -1: one seen at a grazing
// angle, else the one darkest relative to what the other lamps predict for it
// (its leave-one-out prediction, so a shadowed lamp cannot hide by pulling the
// fit toward itself) if that is below the ratio.
int worst_lamp(const PixelSamples& s, const std::array<bool, kMaxLamps>& used, const Fit& fit,
               const NormalParams& params) {
  const float albedo = std::sqrt(fit.g.dot(fit.g));
  int worst = -1;
  float worst_ratio = static_cast<float>(params.shadow_ratio);
  for (int k = 0; k < s.count; ++k) {
    if (!used[k])
      continue;
    const cv::Vec3f& l = s.direction[k];
    const float predicted = l.dot(fit.g);
    if (predicted <= static_cast<float>(params.min_cosine) * albedo)
      return k;
    const float leverage = l.dot(fit.a_inv * l);
    if (leverage > 0.99f)
      continue;  // no other lamps constrain this one
    const float residual = s.value[k] - predicted;
    const float predicted_by_others = s.value[k] - residual / (1.0f - leverage);
    if (predicted_by_others <= 0.0f)
      continue;
    const float ratio = s.value[k] / predicted_by_others;
    if (ratio < worst_ratio) {
      worst_ratio = ratio;
      worst = k;
    }
  }
  return worst;
}

std::array<bool, kMaxLamps> initial_selection(const PixelSamples& s, const NormalParams& params) {
  float brightest = 0.0f;
  for (int k = 0; k < s.count; ++k) {
    if (s.usable[k])
      brightest = std::max(brightest, s.value[k]);
  }
  std::array<bool, kMaxLamps> used{};
  const float floor = static_cast<float>(params.shadow_fraction) * brightest;
  for (int k = 0; k < s.count; ++k)
    used[k] = s.usable[k] && s.value[k] > floor;
  return used;
}

int count(const std::array<bool, kMaxLamps>& used) {
  int n = 0;
  for (bool u : used)
    n += u ? 1 : 0;
  return n;
}

struct PixelResult {
  Fit fit;
  std::array<bool, kMaxLamps> used{};
  float residual = 0.0f;
};

PixelResult fit_pixel(const PixelSamples& s, const NormalParams& params) {
  PixelResult result;
  result.used = initial_selection(s, params);
  while (count(result.used) >= params.min_lamps) {
    result.fit = solve(s, result.used);
    if (!result.fit.ok)
      return result;
    const int worst = worst_lamp(s, result.used, result.fit, params);
    if (worst < 0)
      break;
    result.used[worst] = false;
    result.fit.ok = false;
  }
  if (!result.fit.ok)
    return result;
  double sum = 0.0;
  for (int k = 0; k < s.count; ++k) {
    if (!result.used[k])
      continue;
    const double error = s.value[k] - s.direction[k].dot(result.fit.g);
    sum += error * error;
  }
  const double albedo = cv::norm(result.fit.g);
  result.residual = static_cast<float>(std::sqrt(sum / count(result.used)) / albedo);
  return result;
}

NormalMaps allocate(cv::Size size) {
  return {cv::Mat(size, CV_32FC3), cv::Mat(size, CV_32FC1), cv::Mat(size, CV_8UC1),
          cv::Mat(size, CV_8UC1),  cv::Mat(size, CV_32FC1), cv::Mat(size, CV_8UC1)};
}

void store(const PixelResult& r, int row, int col, NormalMaps& out) {
  uchar bits = 0;
  for (int k = 0; k < kMaxLamps; ++k)
    bits |= r.used[k] ? static_cast<uchar>(1u << k) : 0;
  const bool ok = r.fit.ok;
  const float albedo = ok ? static_cast<float>(cv::norm(r.fit.g)) : 0.0f;
  out.normals.at<cv::Vec3f>(row, col) = ok ? r.fit.g / albedo : cv::Vec3f();
  out.albedo.at<float>(row, col) = albedo;
  out.lamps_used.at<uchar>(row, col) = ok ? static_cast<uchar>(count(r.used)) : 0;
  out.lamp_bits.at<uchar>(row, col) = ok ? bits : 0;
  out.residual.at<float>(row, col) = ok ? r.residual : 0.0f;
  out.valid.at<uchar>(row, col) = ok ? 255 : 0;
}

void check_inputs(const std::vector<CorrectedImage>& images, const std::vector<cv::Vec3d>& lamps) {
  if (images.size() != lamps.size() || images.size() < 3 || images.size() > kMaxLamps) {
    throw std::invalid_argument("photometric stereo needs 3 to 8 images, one per lamp position");
  }
  for (const auto& image : images) {
    if (image.value.size() != images.front().value.size()) {
      throw std::invalid_argument("corrected images differ in size");
    }
  }
}

}  // namespace

NormalMaps estimate_normals(const std::vector<CorrectedImage>& images,
                            const std::vector<cv::Vec3d>& lamps_mm, const cv::Matx33d& px_to_mm,
                            const NormalParams& params) {
  check_inputs(images, lamps_mm);
  const cv::Size size = images.front().value.size();
  NormalMaps out = allocate(size);
  cv::parallel_for_(cv::Range(0, size.height), [&](const cv::Range& rows) {
    PixelSamples s;
    s.count = static_cast<int>(images.size());
    std::array<const float*, kMaxLamps> value{};
    std::array<const uchar*, kMaxLamps> valid{};
    for (int row = rows.start; row < rows.end; ++row) {
      for (int k = 0; k < s.count; ++k) {
        value[k] = images[k].value.ptr<float>(row);
        valid[k] = images[k].valid.ptr<uchar>(row);
      }
      for (int col = 0; col < size.width; ++col) {
        const cv::Point2d p = pixel_to_world(px_to_mm, col, row);
        for (int k = 0; k < s.count; ++k) {
          s.direction[k] =
              lamp_ray(lamps_mm[k], static_cast<float>(p.x), static_cast<float>(p.y)).direction;
          s.value[k] = value[k][col];
          s.usable[k] = valid[k][col] != 0;
        }
        store(fit_pixel(s, params), row, col, out);
      }
    }
  });
  return out;
}

}  // namespace horizon::pipeline
