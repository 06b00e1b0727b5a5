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
  in.fail("type", "unknown shape type '" + type + "'");
}

// Relief is added to what is below; solids stand on it.
Combine default_combine(const std::string& type) {
  const bool relief = type == "bump" || type == "groove" || type == "pit" || type == "noise";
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
