#include "canvas.hpp"
#include "horizon/sim/height_field.hpp"

namespace horizon::sim {

HeightField rasterize(const Scene& scene, const GridSpec& spec) {
  detail::Canvas canvas(spec, scene.background_albedo);
  if (scene.base) {
    detail::paint_height_image(canvas, *scene.base);
  }
  for (const Print& print : scene.prints) {
    detail::paint_print(canvas, print);
  }
  for (const Solid& solid : scene.solids) {
    detail::paint_shape(canvas, solid);
  }
  return HeightField(spec, canvas.height, canvas.albedo);
}

}  // namespace horizon::sim
