#pragma once

#include "horizon/sim/renderer.hpp"

namespace horizon::sim::detail {

// Casts every pixel's ray into the height field and describes what it meets,
// including the exact horizons and the sky view they imply.
SurfaceView view_surface(const HeightField& field, const PinholeCamera& camera);

// One lamp's direct irradiance and shadow masks over the visible surface.
LampShading shade(const HeightField& field, const SurfaceView& surface, const SimLamp& lamp);

}  // namespace horizon::sim::detail
