#pragma once

// A scene on the bench: a height field (mm, world frame of DESIGN.md) and an
// albedo map, described as primitives composed in order. Settings only: the
// rasterised grids live in HeightField.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "horizon/sim/material.hpp"

namespace horizon::sim {

// How a primitive's height combines with what is already there.
enum class Combine {
  Max,  // a solid standing on the surface (boxes, cubes, a washer)
  Add,  // relief added to the surface (bumps, noise, grooves with negative depth)
};

// Where a primitive sits: centre in mm and rotation about z (counter-clockwise
// seen from the camera, i.e. from +x toward +y).
struct Placement {
  cv::Point2d center_mm{0.0, 0.0};
  double rotation_deg = 0.0;
};

struct Box {
  Placement at;
  cv::Size2d size_mm{10.0, 10.0};
  double height_mm = 10.0;
};

struct Cylinder {
  Placement at;
  double radius_mm = 5.0;
  double height_mm = 5.0;
};

// A washer: a flat ring of given thickness.
struct Ring {
  Placement at;
  double outer_radius_mm = 10.0;
  double inner_radius_mm = 5.0;
  double thickness_mm = 1.5;
};

// A round tube lying on the surface along a polyline (a loop of string when closed).
struct Tube {
  std::vector<cv::Point2d> path_mm;
  bool closed = true;
  double radius_mm = 1.5;
};

// Thin sheets stacked like paper, each shifted and turned a little from the one below.
struct Layers {
  Placement at;
  cv::Size2d size_mm{40.0, 30.0};
  int count = 3;
  double thickness_mm = 0.5;
  cv::Point2d shift_mm{2.0, -1.5};  // per layer
  double turn_deg = 4.0;            // per layer
};

struct Hemisphere {
  Placement at;
  double radius_mm = 5.0;
};

// A smooth Gaussian bump; a negative amplitude makes a dent.
struct Bump {
  Placement at;
  double amplitude_mm = 2.0;
  double sigma_mm = 5.0;
};

// A straight groove with a rounded (cosine) cross-section, cut into the surface.
struct Groove {
  Placement at;  // rotation_deg turns the groove from running along x
  double length_mm = 50.0;
  double width_mm = 4.0;
  double depth_mm = 2.0;  // positive: cut down
};

// A round pit with a flat floor.
struct Pit {
  Placement at;
  double radius_mm = 3.0;
  double depth_mm = 2.0;
};

// Smooth band-limited noise (plaster): random lattice values smoothed and
// interpolated, scaled to the given RMS height, anchored to the world frame.
struct Noise {
  cv::Rect2d region_mm;  // x, y = lower-left corner (min x, min y)
  double rms_mm = 1.0;
  double wavelength_mm = 12.0;
  std::uint64_t seed = 1;
};

// Rough ground (foam, felt, paper, stone): band-limited micro-relief, random
// pits and bumps (cosine cups), and an albedo texture multiplying what is
// printed below. Added to the surface; `ground_kind` gives the four materials.
struct Ground {
  cv::Rect2d region_mm;
  double relief_rms_mm = 0.03;
  double relief_wavelength_mm = 0.8;
  double pit_density_per_mm2 = 1.0;   // pits and bumps per mm^2
  cv::Vec2d pit_radius_mm{0.1, 0.3};  // uniform in [min, max]
  cv::Vec2d pit_depth_mm{0.05, 0.3};
  double bump_fraction = 0.2;  // of the pits, this fraction stands up instead
  double albedo_rms = 0.06;    // relative spread of the albedo texture
  double albedo_wavelength_mm = 0.5;
  std::uint64_t seed = 1;
};

// A coin: a disc with a 45-degree bevelled edge, a raised rim and a low-relief
// design (a motif and a ring of twelve stars) on its field.
struct Coin {
  Placement at;
  double radius_mm = 12.875;  // a 2-euro coin: 25.75 mm across
  double thickness_mm = 2.2;  // at the rim
  double bevel_mm = 0.3;
  double rim_width_mm = 1.0;
  double rim_height_mm = 0.15;  // the rim above the field
  double relief_mm = 0.15;      // the design above the field
  std::uint64_t seed = 1;
};

// A plain weave: warp threads along y and weft along x (before rotation), each
// passing over and under the other at every crossing; elliptical cross-sections.
struct Weave {
  cv::Rect2d region_mm;
  double rotation_deg = 0.0;
  double pitch_mm = 1.0;   // thread spacing
  double thread_mm = 0.8;  // thread width
  double height_mm = 0.4;  // of the cloth, crossing over crossing
};

// Letters carved with a V-cut (Hershey simplex font), centred on the point.
struct Engraving {
  cv::Point2d center_mm{0.0, 0.0};
  std::string text = "HORIZON";  // '\n' separates lines
  double letter_mm = 12.0;       // capital height
  double stroke_mm = 1.6;        // width of the cut at the surface
  double depth_mm = 1.2;
};

// ---- printed albedo patterns -----------------------------------------------
struct Checker {
  cv::Rect2d region_mm;  // x, y = lower-left corner
  double square_mm = 20.0;
  double dark = 0.1;
  double light = 0.85;
};

struct Stripes {
  cv::Rect2d region_mm;
  double period_mm = 10.0;
  double angle_deg = 0.0;  // stripes run along this direction
  double dark = 0.2;
  double light = 0.8;
};

// Text-like print: lines of small dark blobs of random width, like words.
struct TextBlobs {
  cv::Rect2d region_mm;
  double line_pitch_mm = 8.0;
  double glyph_mm = 3.0;
  double ink = 0.08;
  std::uint64_t seed = 1;
};

// Band-limited albedo noise (paper, dyed cloth): mean +- rms, anchored to the region.
struct AlbedoNoise {
  cv::Rect2d region_mm;
  double mean = 0.6;
  double rms = 0.05;
  double wavelength_mm = 2.0;
  std::uint64_t seed = 1;
};

using Shape = std::variant<Box, Cylinder, Ring, Tube, Layers, Hemisphere, Bump, Groove, Pit, Noise,
                           Ground, Coin, Weave, Engraving>;
using Print = std::variant<Checker, Stripes, TextBlobs, AlbedoNoise>;

// A shape, how it combines, and the albedo painted where it is the top surface.
struct Solid {
  Shape shape;
  Combine combine = Combine::Max;
  std::optional<double> albedo;
  // Where the solid is the top surface; none: Lambertian. A metal's albedo is its colour.
  std::optional<Material> material = std::nullopt;
};

// The four grounds of docs/sim.md: "foam", "felt", "paper", "stone" (throws otherwise).
Ground ground_kind(const std::string& kind, const cv::Rect2d& region_mm, std::uint64_t seed);

// A height field given as an image: value · scale = height in mm.
struct HeightImage {
  cv::Mat heights;  // CV_32FC1 (or 16-bit, converted on load), row 0 = north edge
  double mm_per_unit = 1.0;
  double offset_mm = 0.0;  // added after scaling (negative heights allowed)
  double pixel_mm = 0.5;   // size of one image pixel on the target
  cv::Point2d center_mm{0.0, 0.0};
};

struct Scene {
  std::string name;
  cv::Size2d extent_mm{300.0, 220.0};  // centred on the origin; must fit the camera's view
  double background_albedo = 0.8;
  std::optional<HeightImage> base;  // rasterised first, then prints, then solids
  std::vector<Print> prints;
  std::vector<Solid> solids;
  std::optional<Material> background_material = std::nullopt;  // none: Lambertian
  // The width of the view the scene is made for (a coin wants a macro lens):
  // the sim rig sets the camera's field of view to frame it. None: the rig's.
  std::optional<double> view_width_mm = std::nullopt;
};

// ---- calibration targets ---------------------------------------------------
struct CheckerboardTarget {
  int inner_cols = 9;  // inner corners along a row
  int inner_rows = 6;
  double square_mm = 30.0;
  double dark = 0.05;
  double light = 0.85;
  double paper = 0.9;  // albedo of the white margin around the board
};

Scene white_reference_scene(double albedo = 1.0);
Scene checkerboard_scene(const CheckerboardTarget& board);

// ---- presets and files -----------------------------------------------------
std::vector<std::string> preset_names();
// Throws std::invalid_argument naming the known presets.
Scene preset_scene(const std::string& name);
// A preset name, or a path to a scene JSON file (docs/sim.md).
Scene load_scene(const std::string& name_or_path);

// Throws std::invalid_argument with the JSON path of the offending value.
Scene scene_from_json(const nlohmann::json& json, const std::filesystem::path& base_dir = {});
// A scene file's text, as load_scene reads it: `source` names it in errors,
// a height image is looked up in `base_dir`. Throws std::invalid_argument.
Scene parse_scene(const std::string& json_text, const std::string& source,
                  const std::filesystem::path& base_dir = {});

}  // namespace horizon::sim
