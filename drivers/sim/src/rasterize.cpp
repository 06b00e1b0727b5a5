#include "canvas.hpp"
#include "horizon/sim/height_field.hpp"

namespace horizon::sim {

namespace {

bool has_material(const Scene& scene) {
  if (scene.background_material) {
    return true;
  }
  for (const Solid& solid : scene.solids) {
    if (solid.material) {
      return true;
    }
  }
  return false;
}

// A metal keeps (1 - m) of its albedo diffuse; the rest is its specular colour.
void paint_solid(detail::Canvas& canvas, const Solid& solid) {
  if (!solid.material || canvas.materials.index.empty()) {
    canvas.ink_material = 0;
    detail::paint_shape(canvas, solid);
    return;
  }
  Solid diffuse = solid;
  const double colour = solid.albedo.value_or(0.0);
  if (solid.albedo) {
    diffuse.albedo = diffuse_albedo(*solid.material, *solid.albedo);
  }
  canvas.ink_material = canvas.add_lobe(lobe_of(*solid.material, colour));
  detail::paint_shape(canvas, diffuse);
  canvas.ink_material = 0;
}

}  // namespace

HeightField rasterize(const Scene& scene, const GridSpec& spec) {
  const double background = scene.background_material ? diffuse_albedo(*scene.background_material,
                                                                       scene.background_albedo)
                                                      : scene.background_albedo;
  detail::Canvas canvas(spec, background);
  if (has_material(scene)) {
    std::optional<SpecularLobe> lobe;
    if (scene.background_material) {
      lobe = lobe_of(*scene.background_material, scene.background_albedo);
    }
    canvas.use_materials(lobe);
  }
  if (scene.base) {
    detail::paint_height_image(canvas, *scene.base);
  }
  for (const Print& print : scene.prints) {
    detail::paint_print(canvas, print);
  }
  for (const Solid& solid : scene.solids) {
    paint_solid(canvas, solid);
  }
  return HeightField(spec, canvas.height, canvas.albedo, std::move(canvas.materials));
}

}  // namespace horizon::sim
