#pragma once

// Internal: the grids being rasterised and the one operation every primitive
// uses, painting a height profile over a bounding box.

#include <cmath>
#include <functional>
#include <limits>
#include <opencv2/core.hpp>
#include <optional>

#include "horizon/sim/height_field.hpp"

namespace horizon::sim::detail {

// A profile returns the primitive's height at a world point, or NaN outside it.
using Profile = std::function<float(double x_mm, double y_mm)>;

inline constexpr float kOutside = std::numeric_limits<float>::quiet_NaN();

struct Canvas {
  GridSpec spec;
  cv::Mat height;  // CV_32FC1
  cv::Mat albedo;  // CV_32FC1
  // Only when the scene has a material: the lobe index per cell (0 Lambertian).
  MaterialMap materials;
  std::uint8_t ink_material = 0;  // what the solid being painted puts where it is on top

  Canvas(const GridSpec& grid, double background_albedo);
  // Allocates the material map, the background's lobe as index 1 if it has one.
  void use_materials(const std::optional<SpecularLobe>& background);
  // Adds a lobe to the table; returns its index.
  std::uint8_t add_lobe(const SpecularLobe& lobe);
  cv::Point2d center_of(int row, int col) const;
  // The cells whose centres may lie in a world rectangle, clipped to the grid.
  cv::Rect cells_of(const cv::Rect2d& area_mm) const;
  void paint(const cv::Rect2d& bounds_mm, const Profile& profile, Combine combine,
             std::optional<double> albedo);
  void print(const cv::Rect2d& bounds_mm, const std::function<float(double, double)>& albedo_at);
};

// Local coordinates of a world point relative to a placement (undoing its rotation).
cv::Point2d to_local(const Placement& at, double x_mm, double y_mm);
// A square bounding box of the given radius around a placement.
cv::Rect2d around(const Placement& at, double radius_mm);

void paint_shape(Canvas& canvas, const Solid& solid);
void paint_print(Canvas& canvas, const Print& print);
void paint_height_image(Canvas& canvas, const HeightImage& image);

}  // namespace horizon::sim::detail
