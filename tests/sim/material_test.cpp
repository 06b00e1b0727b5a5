// The GGX / Cook-Torrance lobe (horizon/sim/material.hpp): its normalisation,
// its reflectance at normal incidence and how its width follows the roughness.

#include "horizon/sim/material.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace horizon::sim {
namespace {

constexpr double kPi = std::numbers::pi;

// Midpoint rule over the hemisphere in (theta, phi); theta finer near the pole,
// where narrow lobes live.
template <class F>
double over_hemisphere(F f, int steps = 4000) {
  double sum = 0.0;
  const double dt = 0.5 * kPi / steps;
  for (int i = 0; i < steps; ++i) {
    const double t = (i + 0.5) * dt;
    sum += f(t) * std::sin(t) * dt * 2.0 * kPi;  // isotropic about n: phi integrates to 2 pi
  }
  return sum;
}

TEST(Material, GgxDistributionIsNormalisedOverProjectedHalfVectors) {
  for (const double alpha : {0.04, 0.1, 0.3, 0.6, 1.0}) {
    const double total = over_hemisphere(
        [&](double t) { return ggx_distribution(alpha, std::cos(t)) * std::cos(t); });
    EXPECT_NEAR(total, 1.0, 2e-3) << "alpha " << alpha;
  }
}

// The directional-hemispherical reflectance of a smooth metal lit straight on
// is its F0 (Fresnel at normal incidence), less the little Smith masking takes.
TEST(Material, MetalReflectsItsF0AtNormalIncidence) {
  const cv::Vec3d n(0, 0, 1);
  for (const double f0 : {0.56, 0.9}) {
    const SpecularLobe lobe = lobe_of(Material{0.15, 1.0, 0.04}, f0);
    EXPECT_NEAR(lobe.f0, f0, 1e-6);
    // Integrate over outgoing directions in the plane x-z, rotated about n.
    double reflectance = 0.0;
    const int steps = 20000;
    const double dt = 0.5 * kPi / steps;
    for (int i = 0; i < steps; ++i) {
      const double t = (i + 0.5) * dt;
      const cv::Vec3d v(std::sin(t), 0.0, std::cos(t));
      reflectance += specular_brdf(lobe, n, n, v) * std::cos(t) * std::sin(t) * dt * 2.0 * kPi;
    }
    EXPECT_NEAR(reflectance, f0, 0.02 * f0) << "F0 " << f0;
    EXPECT_LE(reflectance, f0 + 1e-9);
  }
}

TEST(Material, DielectricF0IsTheBaseReflectanceAndItsDiffusePartStays) {
  const Material plastic{0.5, 0.0, 0.04};
  EXPECT_NEAR(lobe_of(plastic, 0.7).f0, 0.04, 1e-7);
  EXPECT_DOUBLE_EQ(diffuse_albedo(plastic, 0.7), 0.7);
  const Material worn_coin{0.3, 0.7, 0.04};
  EXPECT_NEAR(lobe_of(worn_coin, 0.8).f0, 0.3 * 0.04 + 0.7 * 0.8, 1e-6);
  EXPECT_NEAR(diffuse_albedo(worn_coin, 0.8), 0.24, 1e-12);
  EXPECT_NEAR(lobe_of(worn_coin, 0.8).alpha, 0.09, 1e-7);
}

TEST(Material, SchlickFresnelRisesToOneAtGrazing) {
  EXPECT_DOUBLE_EQ(schlick_fresnel(0.04, 1.0), 0.04);
  EXPECT_NEAR(schlick_fresnel(0.04, 0.0), 1.0, 1e-12);
  EXPECT_NEAR(schlick_fresnel(0.04, 0.5), 0.04 + 0.96 / 32.0, 1e-12);
}

// Half width at half maximum of D, in degrees of the half-vector off the normal.
double half_width_deg(double roughness) {
  const double alpha = roughness * roughness;
  const double peak = ggx_distribution(alpha, 1.0);
  double t = 0.0;
  while (ggx_distribution(alpha, std::cos(t)) > 0.5 * peak) {
    t += 1e-5;
  }
  return t * 180.0 / kPi;
}

TEST(Material, LobeNarrowsWithRoughness) {
  const double rough = half_width_deg(0.6);
  const double medium = half_width_deg(0.3);
  const double polished = half_width_deg(0.1);
  EXPECT_LT(medium, rough);
  EXPECT_LT(polished, medium);
  // For GGX, tan(theta_half) = alpha sqrt((sqrt(2) - 1) / (1 - sqrt(2) alpha^2)),
  // about 0.644 alpha for small alpha.
  const auto expected = [](double alpha) {
    return alpha * std::sqrt((std::sqrt(2.0) - 1.0) / (1.0 - std::sqrt(2.0) * alpha * alpha));
  };
  EXPECT_NEAR(std::tan(medium * kPi / 180.0), expected(0.09), 1e-4);
  EXPECT_NEAR(std::tan(polished * kPi / 180.0), expected(0.01), 1e-4);
}

TEST(Material, NothingBelowTheHorizon) {
  const SpecularLobe lobe{0.09F, 0.9F};
  const cv::Vec3d n(0, 0, 1);
  EXPECT_EQ(specular_brdf(lobe, n, cv::Vec3d(0, 0.6, -0.8), n), 0.0);
  EXPECT_EQ(specular_brdf(lobe, n, n, cv::Vec3d(0.6, 0, -0.8)), 0.0);
  EXPECT_EQ(specular_brdf(SpecularLobe{}, n, n, n), 0.0);  // Lambertian: no lobe
}

}  // namespace
}  // namespace horizon::sim
