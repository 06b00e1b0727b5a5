// The height profiles of the scene's shapes.

#include <cmath>
#include <numbers>

#include "canvas.hpp"
#include "overloaded.hpp"

namespace horizon::sim::detail {

namespace {

float box_profile(const Box& box, double x, double y) {
  const cv::Point2d p = to_local(box.at, x, y);
  const bool inside =
      std::abs(p.x) <= 0.5 * box.size_mm.width && std::abs(p.y) <= 0.5 * box.size_mm.height;
  return inside ? static_cast<float>(box.height_mm) : kOutside;
}

double radius_of(const Placement& at, double x, double y) {
  return std::hypot(x - at.center_mm.x, y - at.center_mm.y);
}

double distance_to_segment(cv::Point2d p, cv::Point2d a, cv::Point2d b) {
  const cv::Point2d ab = b - a;
  const double length2 = ab.dot(ab);
  const double t = length2 > 0.0 ? std::clamp((p - a).dot(ab) / length2, 0.0, 1.0) : 0.0;
  const cv::Point2d closest = a + t * ab;
  return std::hypot(p.x - closest.x, p.y - closest.y);
}

void paint_box(Canvas& canvas, const Box& box, const Solid& solid) {
  const double reach = 0.5 * std::hypot(box.size_mm.width, box.size_mm.height);
  canvas.paint(
      around(box.at, reach), [&](double x, double y) { return box_profile(box, x, y); },
      solid.combine, solid.albedo);
}

void paint_cylinder(Canvas& canvas, const Cylinder& cylinder, const Solid& solid) {
  const auto top = static_cast<float>(cylinder.height_mm);
  canvas.paint(
      around(cylinder.at, cylinder.radius_mm),
      [&](double x, double y) {
        return radius_of(cylinder.at, x, y) <= cylinder.radius_mm ? top : kOutside;
      },
      solid.combine, solid.albedo);
}

void paint_ring(Canvas& canvas, const Ring& ring, const Solid& solid) {
  const auto top = static_cast<float>(ring.thickness_mm);
  canvas.paint(
      around(ring.at, ring.outer_radius_mm),
      [&](double x, double y) {
        const double r = radius_of(ring.at, x, y);
        return r <= ring.outer_radius_mm && r >= ring.inner_radius_mm ? top : kOutside;
      },
      solid.combine, solid.albedo);
}

// A tube lying on the plane: its top is r + sqrt(r^2 - d^2) at distance d from its axis.
void paint_tube_segment(Canvas& canvas, cv::Point2d a, cv::Point2d b, const Tube& tube,
                        const Solid& solid) {
  const double r = tube.radius_mm;
  const cv::Rect2d bounds(std::min(a.x, b.x) - r, std::min(a.y, b.y) - r,
                          std::abs(a.x - b.x) + 2 * r, std::abs(a.y - b.y) + 2 * r);
  canvas.paint(
      bounds,
      [&](double x, double y) {
        const double d = distance_to_segment({x, y}, a, b);
        return d < r ? static_cast<float>(r + std::sqrt(r * r - d * d)) : kOutside;
      },
      solid.combine, solid.albedo);
}

void paint_tube(Canvas& canvas, const Tube& tube, const Solid& solid) {
  const std::size_t n = tube.path_mm.size();
  const std::size_t segments = tube.closed ? n : n - 1;
  for (std::size_t i = 0; n >= 2 && i < segments; ++i) {
    paint_tube_segment(canvas, tube.path_mm[i], tube.path_mm[(i + 1) % n], tube, solid);
  }
}

void paint_layers(Canvas& canvas, const Layers& layers, const Solid& solid) {
  for (int k = 0; k < layers.count; ++k) {
    Box sheet{
        {layers.at.center_mm + k * layers.shift_mm, layers.at.rotation_deg + k * layers.turn_deg},
        layers.size_mm,
        (k + 1) * layers.thickness_mm};
    paint_box(canvas, sheet, solid);
  }
}

void paint_hemisphere(Canvas& canvas, const Hemisphere& sphere, const Solid& solid) {
  const double r = sphere.radius_mm;
  canvas.paint(
      around(sphere.at, r),
      [&](double x, double y) {
        const double d = radius_of(sphere.at, x, y);
        return d < r ? static_cast<float>(std::sqrt(r * r - d * d)) : kOutside;
      },
      solid.combine, solid.albedo);
}

void paint_bump(Canvas& canvas, const Bump& bump, const Solid& solid) {
  const double two_sigma2 = 2.0 * bump.sigma_mm * bump.sigma_mm;
  canvas.paint(
      around(bump.at, 4.0 * bump.sigma_mm),
      [&](double x, double y) {
        const double d = radius_of(bump.at, x, y);
        return static_cast<float>(bump.amplitude_mm * std::exp(-d * d / two_sigma2));
      },
      solid.combine, solid.albedo);
}

void paint_groove(Canvas& canvas, const Groove& groove, const Solid& solid) {
  const double reach = 0.5 * std::hypot(groove.length_mm, groove.width_mm);
  canvas.paint(
      around(groove.at, reach),
      [&](double x, double y) {
        const cv::Point2d p = to_local(groove.at, x, y);
        if (std::abs(p.x) > 0.5 * groove.length_mm || std::abs(p.y) > 0.5 * groove.width_mm) {
          return kOutside;
        }
        const double shape = 0.5 * (1.0 + std::cos(2.0 * std::numbers::pi * p.y / groove.width_mm));
        return static_cast<float>(-groove.depth_mm * shape);
      },
      solid.combine, solid.albedo);
}

void paint_pit(Canvas& canvas, const Pit& pit, const Solid& solid) {
  const auto floor = static_cast<float>(-pit.depth_mm);
  canvas.paint(
      around(pit.at, pit.radius_mm),
      [&](double x, double y) {
        return radius_of(pit.at, x, y) <= pit.radius_mm ? floor : kOutside;
      },
      solid.combine, solid.albedo);
}

}  // namespace

void paint_noise(Canvas& canvas, const Noise& noise);
void paint_ground(Canvas& canvas, const Ground& ground);
void paint_weave(Canvas& canvas, const Weave& weave, const Solid& solid);
void paint_coin(Canvas& canvas, const Coin& coin, const Solid& solid);
void paint_engraving(Canvas& canvas, const Engraving& engraving, const Solid& solid);

void paint_shape(Canvas& canvas, const Solid& solid) {
  std::visit(Overloaded{
                 [&](const Box& s) { paint_box(canvas, s, solid); },
                 [&](const Cylinder& s) { paint_cylinder(canvas, s, solid); },
                 [&](const Ring& s) { paint_ring(canvas, s, solid); },
                 [&](const Tube& s) { paint_tube(canvas, s, solid); },
                 [&](const Layers& s) { paint_layers(canvas, s, solid); },
                 [&](const Hemisphere& s) { paint_hemisphere(canvas, s, solid); },
                 [&](const Bump& s) { paint_bump(canvas, s, solid); },
                 [&](const Groove& s) { paint_groove(canvas, s, solid); },
                 [&](const Pit& s) { paint_pit(canvas, s, solid); },
                 [&](const Noise& s) { paint_noise(canvas, s); },
                 [&](const Ground& s) { paint_ground(canvas, s); },
                 [&](const Coin& s) { paint_coin(canvas, s, solid); },
                 [&](const Weave& s) { paint_weave(canvas, s, solid); },
                 [&](const Engraving& s) { paint_engraving(canvas, s, solid); },
             },
             solid.shape);
}

}  // namespace horizon::sim::detail
