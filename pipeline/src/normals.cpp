#include "horizon/pipeline/normals.hpp"

#include <array>
#include <bit>
#include <cmath>
#include <stdexcept>

#include "horizon/pipeline/geometry.hpp"

namespace horizon::pipeline {
namespace {

constexpr int kMaxLamps = 8;

// One pixel's observations, structure-of-arrays so the per-lamp loops stay
// simple for the compiler. Lamp k is in a set when bit k of the mask is set.
struct PixelSamples {
  int count = 0;
  std::array<float, kMaxLamps> lx{}, ly{}, lz{};  // unit direction to each lamp
  std::array<float, kMaxLamps> value{};
  unsigned usable = 0;  // trusted: reference fine, nothing clipped
};

bool has(unsigned mask, int k) {
  return ((mask >> k) & 1u) != 0;
}

// A symmetric 3x3 matrix by its six distinct entries.
struct Sym3 {
  float xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0;
};

struct Fit {
  float gx = 0, gy = 0, gz = 0;  // albedo * normal
  Sym3 a_inv;  // inverse of the normal-equation matrix, for leave-one-out predictions
  bool ok = false;

  float albedo() const { return std::sqrt(gx * gx + gy * gy + gz * gz); }
  float predict(const PixelSamples& s, int k) const {
    return s.lx[k] * gx + s.ly[k] * gy + s.lz[k] * gz;
  }
  // l^T A^-1 l: how much lamp k's own value decides the fit (1: entirely).
  float leverage(const PixelSamples& s, int k) const {
    const float x = s.lx[k], y = s.ly[k], z = s.lz[k];
    const Sym3& m = a_inv;
    return m.xx * x * x + m.yy * y * y + m.zz * z * z +
           2.0f * (m.xy * x * y + m.xz * x * z + m.yz * y * z);
  }
};

// The inverse by cofactors; false when near singular (the used lamps'
// directions nearly coplanar).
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
// equations. Unused lamps enter with weight 0, which keeps the loop branch-free.
Fit solve(const PixelSamples& s, unsigned used) {
  Sym3 a;
  float bx = 0, by = 0, bz = 0;
  for (int k = 0; k < s.count; ++k) {
    const float w = has(used, k) ? 1.0f : 0.0f;
    const float x = w * s.lx[k], y = w * s.ly[k], z = w * s.lz[k];
    a.xx += x * s.lx[k];
    a.xy += x * s.ly[k];
    a.xz += x * s.lz[k];
    a.yy += y * s.ly[k];
    a.yz += y * s.lz[k];
    a.zz += z * s.lz[k];
    bx += x * s.value[k];
    by += y * s.value[k];
    bz += z * s.value[k];
  }
  Fit fit;
  if (!invert(a, fit.a_inv))
    return fit;
  const Sym3& m = fit.a_inv;
  fit.gx = m.xx * bx + m.xy * by + m.xz * bz;
  fit.gy = m.xy * bx + m.yy * by + m.yz * bz;
  fit.gz = m.xz * bx + m.yz * by + m.zz * bz;
  fit.ok = fit.gz > 0.0f;
  return fit;
}

// The used lamp that most contradicts the fit, or -1: one seen at a grazing
// angle, else the one darkest relative to what the other lamps predict for it
// (its leave-one-out prediction, so a shadowed lamp cannot hide by pulling the
// fit toward itself) if that is below the ratio.
int worst_lamp(const PixelSamples& s, unsigned used, const Fit& fit, const NormalParams& params) {
  const float grazing = static_cast<float>(params.min_cosine) * fit.albedo();
  int worst = -1;
  float worst_ratio = static_cast<float>(params.shadow_ratio);
  for (int k = 0; k < s.count; ++k) {
    if (!has(used, k))
      continue;
    const float predicted = fit.predict(s, k);
    if (predicted <= grazing)
      return k;
    const float leverage = fit.leverage(s, k);
    if (leverage > 0.99f)
      continue;  // no other lamps constrain this one
    const float predicted_by_others = s.value[k] - (s.value[k] - predicted) / (1.0f - leverage);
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

// Trusted lamps brighter than a fraction of the pixel's brightest.
unsigned initial_selection(const PixelSamples& s, const NormalParams& params) {
  float brightest = 0.0f;
  for (int k = 0; k < s.count; ++k) {
    if (has(s.usable, k))
      brightest = std::max(brightest, s.value[k]);
  }
  const float floor = static_cast<float>(params.shadow_fraction) * brightest;
  unsigned used = 0;
  for (int k = 0; k < s.count; ++k) {
    if (has(s.usable, k) && s.value[k] > floor)
      used |= 1u << k;
  }
  return used;
}

struct PixelResult {
  Fit fit;
  unsigned used = 0;
  float residual = 0.0f;
};

float relative_rms(const PixelSamples& s, unsigned used, const Fit& fit) {
  float sum = 0.0f;
  for (int k = 0; k < s.count; ++k) {
    if (!has(used, k))
      continue;
    const float error = s.value[k] - fit.predict(s, k);
    sum += error * error;
  }
  return std::sqrt(sum / static_cast<float>(std::popcount(used))) / fit.albedo();
}

PixelResult fit_pixel(const PixelSamples& s, const NormalParams& params) {
  PixelResult result;
  result.used = initial_selection(s, params);
  while (std::popcount(result.used) >= params.min_lamps) {
    result.fit = solve(s, result.used);
    if (!result.fit.ok)
      return result;
    const int worst = worst_lamp(s, result.used, result.fit, params);
    if (worst < 0)
      break;
    result.used &= ~(1u << worst);
    result.fit.ok = false;
  }
  if (result.fit.ok)
    result.residual = relative_rms(s, result.used, result.fit);
  return result;
}

NormalMaps allocate(cv::Size size) {
  return {cv::Mat(size, CV_32FC3), cv::Mat(size, CV_32FC1), cv::Mat(size, CV_8UC1),
          cv::Mat(size, CV_8UC1),  cv::Mat(size, CV_32FC1), cv::Mat(size, CV_8UC1)};
}

// Output row pointers, so storing a pixel is a handful of writes.
struct OutputRow {
  cv::Vec3f* normals;
  float* albedo;
  uchar* lamps_used;
  uchar* lamp_bits;
  float* residual;
  uchar* valid;

  OutputRow(NormalMaps& out, int row)
      : normals(out.normals.ptr<cv::Vec3f>(row)),
        albedo(out.albedo.ptr<float>(row)),
        lamps_used(out.lamps_used.ptr<uchar>(row)),
        lamp_bits(out.lamp_bits.ptr<uchar>(row)),
        residual(out.residual.ptr<float>(row)),
        valid(out.valid.ptr<uchar>(row)) {}

  void store(int col, const PixelResult& r) const {
    if (!r.fit.ok) {
      normals[col] = cv::Vec3f();
      albedo[col] = residual[col] = 0.0f;
      lamps_used[col] = lamp_bits[col] = valid[col] = 0;
      return;
    }
    const float rho = r.fit.albedo();
    normals[col] = cv::Vec3f(r.fit.gx / rho, r.fit.gy / rho, r.fit.gz / rho);
    albedo[col] = rho;
    lamps_used[col] = static_cast<uchar>(std::popcount(r.used));
    lamp_bits[col] = static_cast<uchar>(r.used);
    residual[col] = r.residual;
    valid[col] = 255;
  }
};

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

void gather(const std::vector<cv::Vec3d>& lamps_mm, const cv::Point2d& p,
            const std::array<const float*, kMaxLamps>& value,
            const std::array<const uchar*, kMaxLamps>& valid, int col, PixelSamples& s) {
  s.usable = 0;
  for (int k = 0; k < s.count; ++k) {
    const cv::Vec3f l =
        lamp_ray(lamps_mm[k], static_cast<float>(p.x), static_cast<float>(p.y)).direction;
    s.lx[k] = l[0];
    s.ly[k] = l[1];
    s.lz[k] = l[2];
    s.value[k] = value[k][col];
    if (valid[k][col] != 0)
      s.usable |= 1u << k;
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
      const OutputRow out_row(out, row);
      for (int col = 0; col < size.width; ++col) {
        gather(lamps_mm, pixel_to_world(px_to_mm, col, row), value, valid, col, s);
        out_row.store(col, fit_pixel(s, params));
      }
    }
  });
  return out;
}

}  // namespace horizon::pipeline
