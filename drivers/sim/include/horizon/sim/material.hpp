#pragma once

// Surface materials beyond Lambert (docs/sim.md, "Materials"): a Cook-Torrance
// microfacet lobe with the GGX (Trowbridge-Reitz) distribution, Smith's
// separable shadowing-masking and Schlick's Fresnel, in glTF's
// metallic-roughness parametrisation. A surface without a material is exactly
// Lambertian, so scenes that name none render as they always did.

#include <opencv2/core.hpp>

namespace horizon::sim {

struct Material {
  double roughness = 0.5;          // perceptual roughness; the GGX alpha is roughness^2
  double metalness = 0.0;          // 0 dielectric .. 1 metal
  double base_reflectance = 0.04;  // the dielectric part's F0 (0.04: most plastics, paint, stone)
};

// A material resolved against the albedo it is painted with: what the renderer needs.
struct SpecularLobe {
  float alpha = 1.0F;  // GGX width, roughness^2
  float f0 = 0.0F;     // reflectance at normal incidence
};

// The metal's colour is its albedo: F0 = (1 - m) * base_reflectance + m * albedo.
SpecularLobe lobe_of(const Material& material, double albedo);
// What stays diffuse: (1 - m) * albedo, the ground truth's albedo.
double diffuse_albedo(const Material& material, double albedo);

// GGX normal distribution D(h), per steradian of half-vector.
double ggx_distribution(double alpha, double cos_nh);
// Smith's masking of one direction for GGX.
double smith_g1(double alpha, double cos_n);
double schlick_fresnel(double f0, double cos_vh);
// The specular BRDF f_s = D G F / (4 (n.l)(n.v)) for unit vectors (0 below the horizon).
double specular_brdf(const SpecularLobe& lobe, const cv::Vec3d& n, const cv::Vec3d& l,
                     const cv::Vec3d& v);

}  // namespace horizon::sim
