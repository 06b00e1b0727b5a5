#include "canvas.hpp"

#include <algorithm>
#include <numbers>
#include <stdexcept>

namespace horizon::sim::detail {

Canvas::Canvas(const GridSpec& grid, double background_albedo) : spec(grid) {
  const int cols = static_cast<int>(std::ceil(grid.area_mm.width / grid.cell_mm));
  const int rows = static_cast<int>(std::ceil(grid.area_mm.height / grid.cell_mm));
  height = cv::Mat::zeros(rows, cols, CV_32FC1);
  albedo = cv::Mat(rows, cols, CV_32FC1, cv::Scalar(background_albedo));
}

void Canvas::use_materials(const std::optional<SpecularLobe>& background) {
  materials.index = cv::Mat::zeros(height.size(), CV_8UC1);
  materials.lobes = {SpecularLobe{1.0F, 0.0F}};
  if (background) {
    materials.index.setTo(add_lobe(*background));
  }
}

std::uint8_t Canvas::add_lobe(const SpecularLobe& lobe) {
  if (materials.lobes.size() >= 256) {
    throw std::invalid_argument("a scene may have at most 255 materials");
  }
  materials.lobes.push_back(lobe);
  return static_cast<std::uint8_t>(materials.lobes.size() - 1);
}

cv::Point2d Canvas::center_of(int row, int col) const {
  return {spec.area_mm.x + (col + 0.5) * spec.cell_mm,
          spec.area_mm.y + spec.area_mm.height - (row + 0.5) * spec.cell_mm};
}

cv::Rect Canvas::cells_of(const cv::Rect2d& area_mm) const {
  const double top = spec.area_mm.y + spec.area_mm.height;
  const int c0 = static_cast<int>(std::floor((area_mm.x - spec.area_mm.x) / spec.cell_mm));
  const int c1 =
      static_cast<int>(std::ceil((area_mm.x + area_mm.width - spec.area_mm.x) / spec.cell_mm));
  const int r0 = static_cast<int>(std::floor((top - area_mm.y - area_mm.height) / spec.cell_mm));
  const int r1 = static_cast<int>(std::ceil((top - area_mm.y) / spec.cell_mm));
  return cv::Rect(c0, r0, c1 - c0 + 1, r1 - r0 + 1) & cv::Rect(0, 0, height.cols, height.rows);
}

void Canvas::paint(const cv::Rect2d& bounds_mm, const Profile& profile, Combine combine,
                   std::optional<double> paint_albedo) {
  const cv::Rect cells = cells_of(bounds_mm);
  const auto ink = static_cast<float>(paint_albedo.value_or(0.0));
  cv::parallel_for_(cv::Range(cells.y, cells.y + cells.height), [&](const cv::Range& rows) {
    for (int r = rows.start; r < rows.end; ++r) {
      float* h = height.ptr<float>(r);
      float* a = albedo.ptr<float>(r);
      std::uint8_t* m = materials.index.empty() ? nullptr : materials.index.ptr<std::uint8_t>(r);
      for (int c = cells.x; c < cells.x + cells.width; ++c) {
        const cv::Point2d p = center_of(r, c);
        const float value = profile(p.x, p.y);
        if (std::isnan(value)) {
          continue;
        }
        const bool on_top = combine == Combine::Add || value >= h[c];
        h[c] = combine == Combine::Add ? h[c] + value : std::max(h[c], value);
        if (paint_albedo && on_top) {
          a[c] = ink;
        }
        // A solid that paints its surface paints its material too (Lambertian if none).
        if (m != nullptr && on_top && (paint_albedo || ink_material != 0)) {
          m[c] = ink_material;
        }
      }
    }
  });
}

void Canvas::print(const cv::Rect2d& bounds_mm,
                   const std::function<float(double, double)>& albedo_at) {
  const cv::Rect cells = cells_of(bounds_mm);
  for (int r = cells.y; r < cells.y + cells.height; ++r) {
    float* a = albedo.ptr<float>(r);
    for (int c = cells.x; c < cells.x + cells.width; ++c) {
      const cv::Point2d p = center_of(r, c);
      if (bounds_mm.contains(p)) {
        a[c] = albedo_at(p.x, p.y);
      }
    }
  }
}

cv::Point2d to_local(const Placement& at, double x_mm, double y_mm) {
  const double angle = -at.rotation_deg * std::numbers::pi / 180.0;
  const double dx = x_mm - at.center_mm.x;
  const double dy = y_mm - at.center_mm.y;
  return {dx * std::cos(angle) - dy * std::sin(angle), dx * std::sin(angle) + dy * std::cos(angle)};
}

cv::Rect2d around(const Placement& at, double radius_mm) {
  return {at.center_mm.x - radius_mm, at.center_mm.y - radius_mm, 2.0 * radius_mm, 2.0 * radius_mm};
}

}  // namespace horizon::sim::detail
