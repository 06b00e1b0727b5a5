// Scene files (docs/sim.md): JSON with the same names as the C++ structs.

#include <fstream>
#include <sstream>
#include <stdexcept>

#include "horizon/json/bounded_parse.hpp"
#include "horizon/sim/scene.hpp"
#include "scene_json_reader.hpp"

namespace horizon::sim {

namespace {

using detail::Reader;

Placement read_placement(const Reader& in) {
  return {in.point("center_mm", cv::Point2d(0.0, 0.0)), in.number("rotation_deg", 0.0)};
}

cv::Vec2d read_range(const Reader& in, const std::string& key, cv::Vec2d fallback) {
  const cv::Point2d range = in.point(key, cv::Point2d(fallback[0], fallback[1]));
  if (range.x < 0.0 || range.y < range.x) {
    in.fail(key, "expected [min, max] with 0 <= min <= max");
  }
  return {range.x, range.y};
}

// A kind's parameters, any of them overridden by its own key.
Ground read_ground(const Reader& in) {
  const std::string kind = in.text("kind", "foam");
  if (kind != "foam" && kind != "felt" && kind != "paper" && kind != "stone") {
    in.fail("kind", "unknown ground kind '" + kind + "' (known: foam, felt, paper, stone)");
  }
  Ground g =
      ground_kind(kind, in.rect("region_mm"), static_cast<std::uint64_t>(in.integer("seed", 1)));
  g.relief_rms_mm = in.number("relief_rms_mm", g.relief_rms_mm);
  g.relief_wavelength_mm = in.number("relief_wavelength_mm", g.relief_wavelength_mm);
  g.pit_density_per_mm2 = in.number("pit_density_per_mm2", g.pit_density_per_mm2);
  g.pit_radius_mm = read_range(in, "pit_radius_mm", g.pit_radius_mm);
  g.pit_depth_mm = read_range(in, "pit_depth_mm", g.pit_depth_mm);
  g.bump_fraction = in.number("bump_fraction", g.bump_fraction);
  g.albedo_rms = in.number("albedo_rms", g.albedo_rms);
  g.albedo_wavelength_mm = in.number("albedo_wavelength_mm", g.albedo_wavelength_mm);
  if (g.relief_wavelength_mm <= 0.0 || g.albedo_wavelength_mm <= 0.0) {
    in.fail(g.relief_wavelength_mm <= 0.0 ? "relief_wavelength_mm" : "albedo_wavelength_mm",
            "must be positive");
  }
  if (g.pit_radius_mm[0] <= 0.0 && g.pit_density_per_mm2 > 0.0) {
    in.fail("pit_radius_mm", "pits need a positive radius");
  }
  return g;
}

Coin read_coin(const Reader& in) {
  const Coin d;
  return {read_placement(in),
          in.number("radius_mm", d.radius_mm),
          in.number("thickness_mm", d.thickness_mm),
          in.number("bevel_mm", d.bevel_mm),
          in.number("rim_width_mm", d.rim_width_mm),
          in.number("rim_height_mm", d.rim_height_mm),
          in.number("relief_mm", d.relief_mm),
          static_cast<std::uint64_t>(in.integer("seed", 1))};
}

Weave read_weave(const Reader& in) {
  const Weave d;
  Weave w{in.rect("region_mm"), in.number("rotation_deg", 0.0), in.number("pitch_mm", d.pitch_mm),
          in.number("thread_mm", d.thread_mm), in.number("height_mm", d.height_mm)};
  if (w.pitch_mm <= 0.0) {
    in.fail("pitch_mm", "must be positive");
  }
  return w;
}

Engraving read_engraving(const Reader& in) {
  const Engraving d;
  Engraving e{in.point("center_mm", cv::Point2d(0.0, 0.0)), in.text("text"),
              in.number("letter_mm", d.letter_mm), in.number("stroke_mm", d.stroke_mm),
              in.number("depth_mm", d.depth_mm)};
  if (e.letter_mm <= 0.0 || e.stroke_mm <= 0.0) {
    in.fail(e.letter_mm <= 0.0 ? "letter_mm" : "stroke_mm", "must be positive");
  }
  return e;
}

Shape read_shape(const Reader& in, const std::string& type) {
  if (type == "box") {
    return Box{read_placement(in), in.size("size_mm"), in.number("height_mm")};
  }
  if (type == "cylinder") {
    return Cylinder{read_placement(in), in.number("radius_mm"), in.number("height_mm")};
  }
  if (type == "ring") {
    return Ring{read_placement(in), in.number("outer_radius_mm"), in.number("inner_radius_mm"),
                in.number("thickness_mm")};
  }
  if (type == "tube") {
    return Tube{in.points("path_mm"), in.boolean("closed", true), in.number("radius_mm")};
  }
  if (type == "layers") {
    return Layers{read_placement(in),
                  in.size("size_mm"),
                  in.integer("count", 3),
                  in.number("thickness_mm", 0.5),
                  in.point("shift_mm", cv::Point2d(2.0, -1.5)),
                  in.number("turn_deg", 4.0)};
  }
  if (type == "hemisphere") {
    return Hemisphere{read_placement(in), in.number("radius_mm")};
  }
  if (type == "bump") {
    return Bump{read_placement(in), in.number("amplitude_mm"), in.number("sigma_mm")};
  }
  if (type == "groove") {
    return Groove{read_placement(in), in.number("length_mm"), in.number("width_mm"),
                  in.number("depth_mm")};
  }
  if (type == "pit") {
    return Pit{read_placement(in), in.number("radius_mm"), in.number("depth_mm")};
  }
  if (type == "noise") {
    return Noise{in.rect("region_mm"), in.number("rms_mm"), in.number("wavelength_mm"),
                 static_cast<std::uint64_t>(in.integer("seed", 1))};
  }
  if (type == "ground") {
    return read_ground(in);
  }
  if (type == "coin") {
    return read_coin(in);
  }
  if (type == "weave") {
    return read_weave(in);
  }
  if (type == "engraving") {
    return read_engraving(in);
  }
  in.fail("type", "unknown shape type '" + type + "'");
}

double fraction(const Reader& in, const std::string& key, double fallback) {
  const double value = in.number(key, fallback);
  if (value < 0.0 || value > 1.0) {
    in.fail(key, "must be between 0 and 1");
  }
  return value;
}

Material read_material(const Reader& in) {
  const Material d;
  return {fraction(in, "roughness", d.roughness), fraction(in, "metalness", d.metalness),
          fraction(in, "base_reflectance", d.base_reflectance)};
}

// Relief is added to what is below; solids stand on it.
Combine default_combine(const std::string& type) {
  const bool relief = type == "bump" || type == "groove" || type == "pit" || type == "noise" ||
                      type == "ground" || type == "engraving";
  return relief ? Combine::Add : Combine::Max;
}

Solid read_solid(const Reader& in) {
  const std::string type = in.text("type");
  Solid solid{read_shape(in, type), default_combine(type), {}};
  if (in.has("combine")) {
    const std::string combine = in.text("combine");
    if (combine != "max" && combine != "add") {
      in.fail("combine", "expected \"max\" or \"add\"");
    }
    solid.combine = combine == "max" ? Combine::Max : Combine::Add;
  }
  if (in.has("albedo")) {
    solid.albedo = in.number("albedo");
  }
  if (in.has("material")) {
    const Reader material = in.child("material");
    solid.material = read_material(material);
    // A metal's colour is its albedo: without one it would be black.
    if (solid.material->metalness > 0.0 && !solid.albedo) {
      material.fail("metalness", "a metal needs the solid's \"albedo\" (its colour)");
    }
  }
  return solid;
}

Print read_print(const Reader& in) {
  const std::string type = in.text("type");
  if (type == "checker") {
    return Checker{in.rect("region_mm"), in.number("square_mm"), in.number("dark", 0.1),
                   in.number("light", 0.85)};
  }
  if (type == "stripes") {
    return Stripes{in.rect("region_mm"), in.number("period_mm"), in.number("angle_deg", 0.0),
                   in.number("dark", 0.2), in.number("light", 0.8)};
  }
  if (type == "text") {
    return TextBlobs{in.rect("region_mm"), in.number("line_pitch_mm", 8.0),
                     in.number("glyph_mm", 3.0), in.number("ink", 0.08),
                     static_cast<std::uint64_t>(in.integer("seed", 1))};
  }
  if (type == "noise") {
    const AlbedoNoise d;
    return AlbedoNoise{in.rect("region_mm"), in.number("mean", d.mean), in.number("rms", d.rms),
                       in.number("wavelength_mm", d.wavelength_mm),
                       static_cast<std::uint64_t>(in.integer("seed", 1))};
  }
  in.fail("type", "unknown print type '" + type + "'");
}

Scene scene_of(const bounded_json::Parsed<nlohmann::json>& parsed, const std::string& source,
               const std::filesystem::path& base_dir) {
  if (!parsed.value) {
    throw std::invalid_argument(source + ": " + parsed.failure.message());
  }
  return scene_from_json(*parsed.value, base_dir);
}

}  // namespace

Scene scene_from_json(const nlohmann::json& json, const std::filesystem::path& base_dir) {
  const Reader in(json, "");
  Scene scene;
  scene.name = in.text("name", "scene");
  scene.extent_mm = in.size("extent_mm", cv::Size2d(300.0, 220.0));
  scene.background_albedo = in.number("background_albedo", 0.8);
  if (in.has("background_material")) {
    scene.background_material = read_material(in.child("background_material"));
  }
  if (in.has("view_width_mm")) {
    scene.view_width_mm = in.number("view_width_mm");
    if (*scene.view_width_mm <= 0.0) {
      in.fail("view_width_mm", "must be positive");
    }
  }
  if (in.has("height_image")) {
    scene.base = detail::read_height_image(in.child("height_image"), base_dir);
  }
  for (const Reader& print : in.children("prints")) {
    scene.prints.push_back(read_print(print));
  }
  for (const Reader& solid : in.children("solids")) {
    scene.solids.push_back(read_solid(solid));
  }
  return scene;
}

Scene load_scene(const std::string& name_or_path) {
  for (const std::string& preset : preset_names()) {
    if (preset == name_or_path) {
      return preset_scene(preset);
    }
  }
  std::ifstream file(name_or_path);
  if (!file) {
    throw std::invalid_argument("'" + name_or_path +
                                "' is neither a scene preset nor a readable file");
  }
  return scene_of(bounded_json::try_parse(file), name_or_path,
                  std::filesystem::path(name_or_path).parent_path());
}

Scene parse_scene(const std::string& json_text, const std::string& source,
                  const std::filesystem::path& base_dir) {
  return scene_of(bounded_json::try_parse(json_text), source, base_dir);
}

}  // namespace horizon::sim
