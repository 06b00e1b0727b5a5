#include "marching.hpp"

#include <algorithm>
#include <cmath>

namespace horizon::sim::detail {

namespace {

cv::Point3d along(const cv::Point3d& origin, const cv::Vec3d& ray, double z) {
  const double s = origin.z - z;  // the ray's z component is -1
  return {origin.x + s * ray[0], origin.y + s * ray[1], z};
}

double clearance(const HeightField& field, const cv::Point3d& p) {
  return p.z - field.height_at(p.x, p.y);
}

// Refines a crossing between a z above the surface and one at or below it.
cv::Point3d bisect(const HeightField& field, const cv::Point3d& origin, const cv::Vec3d& ray,
                   double z_above, double z_below) {
  for (int i = 0; i < 10; ++i) {
    const double z = 0.5 * (z_above + z_below);
    (clearance(field, along(origin, ray, z)) > 0.0 ? z_above : z_below) = z;
  }
  const cv::Point3d hit = along(origin, ray, z_below);
  return {hit.x, hit.y, field.height_at(hit.x, hit.y)};
}

// How far down a ray at z may jump while staying clear of the surface.
double clear_drop(const HeightField& field, const cv::Point3d& p, double horizontal_speed) {
  for (int level = field.top_level(); level >= 0; --level) {
    const double top = field.max_near(level, p.x, p.y);
    if (top < p.z) {
      const double reach = field.skip_mm(level) / std::max(horizontal_speed, 1e-9);
      return std::min(p.z - top, reach);
    }
  }
  return 0.0;
}

}  // namespace

cv::Point3d first_hit(const HeightField& field, const cv::Point3d& origin, const cv::Vec3d& ray) {
  const double speed = std::hypot(ray[0], ray[1]);  // horizontal mm per mm of descent
  // Small in both directions, so a ray cannot step across the corner of a box.
  const double step = 0.25 * field.cell_mm() / std::max(speed, 1.0);
  double z = field.max_height() + 1e-3;
  const double bottom = field.min_height() - 1e-3;
  while (z > bottom) {
    const cv::Point3d p = along(origin, ray, z);
    const double drop = clear_drop(field, p, speed);
    const double next = std::max(z - std::max(drop, step), bottom);
    if (clearance(field, along(origin, ray, next)) <= 0.0) {
      return bisect(field, origin, ray, z, next);
    }
    z = next;
  }
  return along(origin, ray, bottom);
}

namespace {

// Walks a ray over the height field from t = start toward `end`, skipping
// hierarchically wherever the pyramid shows the surface stays below the line
// the caller is testing, and calls `visit(t, q)` at each sample it must look at.
// `line(t)` must not decrease with t; `visit` returns false to stop.
template <class Line, class Visit>
void walk(const HeightField& field, cv::Point2d from, cv::Vec2d dir, double start, double end,
          double step, const Line& line, const Visit& visit) {
  int level = 0;
  for (double t = start; t < end;) {
    const cv::Point2d q(from.x + t * dir[0], from.y + t * dir[1]);
    if (field.max_near(level, q.x, q.y) <= line(t)) {
      t += field.skip_mm(level);
      level = std::min(level + 1, field.top_level());
    } else if (level > 0) {
      --level;
    } else {
      if (!visit(t, q)) {
        return;
      }
      t += step;
    }
  }
}

}  // namespace

double horizon_tan(const HeightField& field, cv::Point2d point, double h0, cv::Vec2d direction) {
  const double top = field.max_height() - h0;
  if (top <= 0.0) {
    return 0.0;
  }
  const cv::Rect2d& area = field.spec().area_mm;
  // The march ends at the grid's edge: beyond it the plane is flat at 0.
  const double end = std::hypot(area.width, area.height);
  double best = 0.0;
  walk(
      field, point, direction, field.cell_mm(), end, field.cell_mm(),
      [&](double t) { return h0 + t * best; },
      [&](double t, cv::Point2d q) {
        if (!field.contains(q.x, q.y) || top <= t * best) {
          return false;
        }
        best = std::max(best, (field.height_at(q.x, q.y) - h0) / t);
        return true;
      });
  return best;
}

bool blocked(const HeightField& field, const cv::Point3d& point, const cv::Vec3d& lamp_mm) {
  const cv::Vec2d toward(lamp_mm[0] - point.x, lamp_mm[1] - point.y);
  const double reach = std::max(std::hypot(toward[0], toward[1]), 1e-9);
  const double rise = (lamp_mm[2] - point.z) / reach;  // mm up per mm across
  // Beyond this the ray is above the highest point of the scene.
  const double end = rise > 0.0 ? std::min(reach, (field.max_height() - point.z) / rise) : reach;
  const double start_z = point.z + 0.02 * field.cell_mm() + 1e-4;
  const auto line = [&](double t) { return start_z + t * rise; };
  bool hit = false;
  walk(field, {point.x, point.y}, toward / reach, field.cell_mm(), end, 0.5 * field.cell_mm(), line,
       [&](double t, cv::Point2d q) {
         hit = field.height_at(q.x, q.y) > line(t);
         return !hit;
       });
  return hit;
}

}  // namespace horizon::sim::detail
