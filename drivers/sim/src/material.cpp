#include "horizon/sim/material.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace horizon::sim {

namespace {
// Below this alpha the lobe is a mirror narrower than a grid cell's normal can resolve.
constexpr double kMinAlpha = 1e-3;
}  // namespace

SpecularLobe lobe_of(const Material& material, double albedo) {
  const double m = std::clamp(material.metalness, 0.0, 1.0);
  const double alpha = std::max(material.roughness * material.roughness, kMinAlpha);
  return {static_cast<float>(alpha),
          static_cast<float>((1.0 - m) * material.base_reflectance + m * albedo)};
}

double diffuse_albedo(const Material& material, double albedo) {
  return (1.0 - std::clamp(material.metalness, 0.0, 1.0)) * albedo;
}

double ggx_distribution(double alpha, double cos_nh) {
  const double a2 = alpha * alpha;
  const double d = cos_nh * cos_nh * (a2 - 1.0) + 1.0;
  return a2 / (std::numbers::pi * d * d);
}

double smith_g1(double alpha, double cos_n) {
  const double a2 = alpha * alpha;
  return 2.0 * cos_n / (cos_n + std::sqrt(a2 + (1.0 - a2) * cos_n * cos_n));
}

double schlick_fresnel(double f0, double cos_vh) {
  const double k = 1.0 - std::clamp(cos_vh, 0.0, 1.0);
  const double k2 = k * k;
  return f0 + (1.0 - f0) * k2 * k2 * k;
}

double specular_brdf(const SpecularLobe& lobe, const cv::Vec3d& n, const cv::Vec3d& l,
                     const cv::Vec3d& v) {
  const double nl = n.dot(l);
  const double nv = n.dot(v);
  if (nl <= 0.0 || nv <= 0.0 || lobe.f0 <= 0.0F) {
    return 0.0;
  }
  const cv::Vec3d h = cv::normalize(l + v);
  const double alpha = lobe.alpha;
  const double g = smith_g1(alpha, nl) * smith_g1(alpha, nv);
  return ggx_distribution(alpha, n.dot(h)) * g * schlick_fresnel(lobe.f0, v.dot(h)) /
         (4.0 * nl * nv);
}

}  // namespace horizon::sim
