#pragma once

// Internal: the three marches over the height field. All are exact up to the
// grid's bilinear interpolation and skip empty space with the max blocks.

#include <opencv2/core.hpp>

#include "horizon/sim/height_field.hpp"

namespace horizon::sim::detail {

// The first surface point a camera ray meets (the ray's z component must be -1).
cv::Point3d first_hit(const HeightField& field, const cv::Point3d& origin, const cv::Vec3d& ray);

// tan of the horizon elevation at a surface point (height h0) toward a unit 2D direction.
double horizon_tan(const HeightField& field, cv::Point2d point, double h0, cv::Vec2d direction);

// True when the surface blocks the segment from a surface point to the lamp.
bool blocked(const HeightField& field, const cv::Point3d& point, const cv::Vec3d& lamp_mm);

}  // namespace horizon::sim::detail
