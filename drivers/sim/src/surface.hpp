#pragma once

#include "horizon/sim/renderer.hpp"

namespace horizon::sim::detail {

// Casts every pixel's ray into the height field and describes what it meets,
// including the exact horizons and the sky view they imply.
SurfaceView view_surface(const HeightField& field, const PinholeCamera& camera);

enum class Light : std::uint8_t { Lit, Cast, Attached };

struct Direct {
  Light state;
  float irradiance;  // 0 unless lit
  float specular;    // radiance of the lobe toward the eye, 0 unless lit and specular
};

// The direct light of a lamp at a surface point with normal n, and what a
// specular lobe there reflects toward the eye.
Direct direct_light(const HeightField& field, const cv::Vec3d& p, const cv::Vec3d& n,
                    const SimLamp& lamp, const SpecularLobe& lobe = {},
                    const cv::Vec3d& eye = {0.0, 0.0, 0.0});

// One lamp's direct irradiance and shadow masks over the visible surface. The
// masks are those of each pixel's centre; the irradiance integrates the pixel.
LampShading shade(const HeightField& field, const PinholeCamera& camera, const SurfaceView& surface,
                  const SimLamp& lamp);

// A pixel integrates the light over its area: where the light's state or the
// surface changes within a pixel's neighbourhood (shadow edges, silhouettes),
// the irradiance becomes the mean over 2 x 2 sub-pixel rays. The masks stay.
void integrate_edges(const HeightField& field, const PinholeCamera& camera,
                     const SurfaceView& surface, const SimLamp& lamp, LampShading& shading);

}  // namespace horizon::sim::detail
