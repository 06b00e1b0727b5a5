// The preset scenes, all in one place. Sizes are physical (mm) and chosen to fit
// the default camera's view (600 mm up, 40 degrees: about 437 x 328 mm).

#include <cmath>
#include <numbers>
#include <opencv2/core.hpp>
#include <stdexcept>

#include "horizon/sim/scene.hpp"

namespace horizon::sim {

namespace {

const cv::Size2d kPresetExtent{360.0, 260.0};

cv::Rect2d centred(cv::Size2d size) {
  return {-0.5 * size.width, -0.5 * size.height, size.width, size.height};
}

// A closed, slightly irregular loop like a piece of string dropped on the table.
std::vector<cv::Point2d> string_loop(cv::Point2d center, double radius) {
  std::vector<cv::Point2d> path;
  for (int i = 0; i < 72; ++i) {
    const double t = 2.0 * std::numbers::pi * i / 72.0;
    const double r = radius + 0.18 * radius * std::sin(3.0 * t) + 0.08 * radius * std::cos(5.0 * t);
    path.emplace_back(center.x + r * std::cos(t), center.y + 0.8 * r * std::sin(t));
  }
  return path;
}

Scene small_objects() {
  Scene scene{"small-objects", kPresetExtent, 0.8, {}, {}, {}};
  scene.solids.push_back({Ring{{{-80.0, 50.0}, 0.0}, 14.0, 6.0, 2.0}, Combine::Max, 0.55});
  scene.solids.push_back({Tube{string_loop({60.0, 45.0}, 36.0), true, 1.5}, Combine::Max, 0.7});
  scene.solids.push_back(
      {Layers{{{-70.0, -50.0}, 10.0}, {60.0, 45.0}, 4, 0.5, {3.0, -2.5}, 5.0}, Combine::Max, 0.92});
  const double cube = 7.5;
  scene.solids.push_back({Box{{{30.0, -45.0}, 0.0}, {cube, cube}, cube}, Combine::Max, 0.75});
  scene.solids.push_back({Box{{{75.0, -65.0}, 30.0}, {cube, cube}, cube}, Combine::Max, 0.75});
  scene.solids.push_back({Box{{{10.0, -90.0}, 60.0}, {cube, cube}, cube}, Combine::Max, 0.75});
  scene.solids.push_back({Box{{{-5.0, 20.0}, 15.0}, {cube, cube}, cube}, Combine::Max, 0.75});
  return scene;
}

Scene plaster() {
  Scene scene{"plaster", kPresetExtent, 0.85, {}, {}, {}};
  // The plaster runs beyond the view, as a wall does: no edge in sight.
  const cv::Rect2d area = centred({520.0, 400.0});
  // Steep enough that the 45-degree lamps cast shadows (about 1.4 % of the view),
  // no rougher: interreflection in the hollows already biases photometric
  // stereo by about 1.8 degrees (docs/sim.md).
  scene.solids.push_back({Noise{area, 1.2, 12.0, 11}, Combine::Add, {}});
  scene.solids.push_back({Noise{area, 0.4, 4.0, 12}, Combine::Add, {}});
  scene.solids.push_back({Bump{{{-60.0, 40.0}, 0.0}, 3.0, 7.0}, Combine::Add, {}});
  scene.solids.push_back({Bump{{{70.0, -30.0}, 0.0}, 2.5, 5.0}, Combine::Add, {}});
  scene.solids.push_back({Bump{{{10.0, -70.0}, 0.0}, -2.0, 6.0}, Combine::Add, {}});
  return scene;
}

Scene tall_boxes() {
  Scene scene{"tall-boxes", kPresetExtent, 0.8, {}, {}, {}};
  scene.prints.push_back(Checker{centred(kPresetExtent), 20.0, 0.15, 0.8});
  const double tall = 25.0;
  scene.solids.push_back({Box{{{-90.0, 45.0}, 0.0}, {40.0, 30.0}, tall}, Combine::Max, 0.7});
  scene.solids.push_back({Box{{{60.0, 60.0}, 20.0}, {30.0, 30.0}, tall}, Combine::Max, 0.7});
  scene.solids.push_back({Box{{{-30.0, -60.0}, -10.0}, {50.0, 25.0}, tall}, Combine::Max, 0.7});
  scene.solids.push_back({Box{{{100.0, -50.0}, 0.0}, {25.0, 25.0}, tall}, Combine::Max, 0.7});
  return scene;
}

// The paper's Fig. 6 and 16: an indentation between two raised areas of
// different heights, whose upper area's shadow must not run over the lower one.
Scene grooves() {
  Scene scene{"grooves", kPresetExtent, 0.8, {}, {}, {}};
  scene.solids.push_back({Box{{{-80.0, 0.0}, 0.0}, {124.0, 200.0}, 12.0}, Combine::Max, 0.8});
  scene.solids.push_back({Box{{{59.0, 0.0}, 0.0}, {122.0, 200.0}, 6.0}, Combine::Max, 0.8});
  scene.solids.push_back({Groove{{{-80.0, 40.0}, 0.0}, 90.0, 6.0, 3.0}, Combine::Add, {}});
  scene.solids.push_back({Groove{{{60.0, 0.0}, 90.0}, 150.0, 5.0, 2.5}, Combine::Add, {}});
  scene.solids.push_back({Pit{{{-80.0, -50.0}, 0.0}, 6.0, 3.0}, Combine::Add, {}});
  return scene;
}

// The issue-15 presets are macro scenes, framed by their own view (view_width_mm).
constexpr double kMacroView = 60.0;

// A worn 2-euro coin on grey craft foam: a specular metal object whose 2.2 mm
// edge casts the shadows to measure, on ground that casts small ones of its own.
Scene coin_on_foam() {
  Scene scene{"coin-on-foam", {56.0, 42.0}, 0.5, {}, {}, {}};
  scene.view_width_mm = kMacroView;
  scene.solids.push_back({ground_kind("foam", centred({100.0, 80.0}), 21), Combine::Add, {}});
  Solid coin{Coin{{{2.0, 1.5}, 20.0}, 12.875, 2.2, 0.3, 1.0, 0.15, 0.15, 5}, Combine::Max, 0.8};
  // Polished but worn: 70 % metal (a patina keeps some diffuse light), roughness 0.3.
  coin.material = Material{0.3, 0.7, 0.04};
  scene.solids.push_back(coin);
  return scene;
}

// A gently curved fibre lying on the cloth.
std::vector<cv::Point2d> fibre_path(cv::RNG& rng, const cv::Rect2d& area) {
  cv::Point2d p(rng.uniform(area.x, area.x + area.width),
                rng.uniform(area.y, area.y + area.height));
  double heading = rng.uniform(0.0, 2.0 * std::numbers::pi);
  const double step = rng.uniform(0.5, 1.2);
  std::vector<cv::Point2d> path{p};
  for (int k = 0; k < 4; ++k) {
    heading += rng.uniform(-0.5, 0.5);
    p += cv::Point2d(step * std::cos(heading), step * std::sin(heading));
    path.push_back(p);
  }
  return path;
}

// A plain-woven cloth with stray fibres on it, dyed a little unevenly, with a sheen.
Scene textile() {
  Scene scene{"textile", {56.0, 42.0}, 0.55, {}, {}, {}};
  scene.view_width_mm = kMacroView;
  const cv::Rect2d area = centred({100.0, 80.0});
  scene.prints.push_back(AlbedoNoise{area, 0.55, 0.05, 3.0, 31});
  Solid cloth{Weave{area, 8.0, 0.9, 0.75, 0.35}, Combine::Max, {}};
  cloth.material = Material{0.45, 0.0, 0.04};
  scene.solids.push_back(cloth);
  cv::RNG rng(32);
  for (int i = 0; i < 120; ++i) {
    Solid fibre{Tube{fibre_path(rng, centred({58.0, 44.0})), false, rng.uniform(0.04, 0.06)},
                Combine::Add, 0.7};
    fibre.material = Material{0.35, 0.0, 0.04};
    scene.solids.push_back(fibre);
  }
  return scene;
}

// Letters carved with a V-cut into rough stone.
Scene inscription() {
  Scene scene{"inscription", {112.0, 84.0}, 0.6, {}, {}, {}};
  scene.view_width_mm = 2.0 * kMacroView;
  scene.background_material = Material{0.8, 0.0, 0.04};
  scene.solids.push_back({ground_kind("stone", centred({170.0, 130.0}), 41), Combine::Add, {}});
  scene.solids.push_back(
      {Engraving{{0.0, 0.0}, "HORIZON\nMMXXV", 14.0, 2.2, 1.5}, Combine::Add, {}});
  return scene;
}

}  // namespace

Scene white_reference_scene(double albedo) {
  return Scene{"white-reference", {100.0, 100.0}, albedo, {}, {}, {}};
}

Scene checkerboard_scene(const CheckerboardTarget& board) {
  const double s = board.square_mm;
  const cv::Size2d squares((board.inner_cols + 1) * s, (board.inner_rows + 1) * s);
  Scene scene{
      "checkerboard", {squares.width + 2 * s, squares.height + 2 * s}, board.paper, {}, {}, {}};
  // Centred squares put the origin at the centre of the inner-corner grid (DESIGN.md).
  scene.prints.push_back(Checker{centred(squares), s, board.dark, board.light});
  return scene;
}

std::vector<std::string> preset_names() {
  return {"small-objects", "plaster",      "tall-boxes", "grooves",    "white-reference",
          "checkerboard",  "coin-on-foam", "textile",    "inscription"};
}

Scene preset_scene(const std::string& name) {
  if (name == "small-objects")
    return small_objects();
  if (name == "plaster")
    return plaster();
  if (name == "tall-boxes")
    return tall_boxes();
  if (name == "grooves")
    return grooves();
  if (name == "white-reference")
    return white_reference_scene();
  if (name == "checkerboard")
    return checkerboard_scene(CheckerboardTarget{});
  if (name == "coin-on-foam")
    return coin_on_foam();
  if (name == "textile")
    return textile();
  if (name == "inscription")
    return inscription();
  std::string known;
  for (const std::string& preset : preset_names()) {
    known += (known.empty() ? "" : ", ") + preset;
  }
  throw std::invalid_argument("unknown scene preset '" + name + "' (known: " + known + ")");
}

}  // namespace horizon::sim
