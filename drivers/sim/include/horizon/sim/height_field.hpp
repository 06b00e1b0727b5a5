#pragma once

// The scene rasterised on a regular world grid: heights (mm) and albedo.
// Grid row 0 is the north (max y) edge, so the grids look like the camera's view.

#include <opencv2/core.hpp>
#include <vector>

#include "horizon/sim/scene.hpp"

namespace horizon::sim {

struct GridSpec {
  cv::Rect2d area_mm;  // x, y = lower-left corner (min x, min y)
  double cell_mm = 0.25;
};

// A max pyramid: level k holds, per block of 2^k x 2^k cells, the maximum height
// over that block and its 8 neighbours, so a march may skip 2^k cells whenever
// that bound cannot reach its ray (hierarchical empty-space skipping).
struct MaxPyramid {
  std::vector<cv::Mat> levels;  // CV_32FC1; level 0 is per cell
};

// Which specular lobe each cell has: an index into `lobes`, 0 = Lambertian
// (f0 = 0). Empty when the whole scene is Lambertian.
struct MaterialMap {
  cv::Mat index;  // CV_8UC1
  std::vector<SpecularLobe> lobes;
};

class HeightField {
 public:
  HeightField() = default;
  HeightField(GridSpec spec, cv::Mat height_mm, cv::Mat albedo, MaterialMap materials = {});

  const GridSpec& spec() const { return spec_; }
  const cv::Mat& height() const { return height_; }
  const cv::Mat& albedo() const { return albedo_; }
  double cell_mm() const { return spec_.cell_mm; }
  float max_height() const { return max_height_; }
  float min_height() const { return min_height_; }

  // Bilinear samples at a world position; outside the grid: height 0, the edge albedo.
  float height_at(double x_mm, double y_mm) const;
  float albedo_at(double x_mm, double y_mm) const;
  // Upward unit normal from central differences one cell apart.
  cv::Vec3f normal_at(double x_mm, double y_mm) const;
  bool contains(double x_mm, double y_mm) const;
  // Whether any surface has a specular lobe, and the lobe of the cell at a point.
  bool has_specular() const { return !materials_.index.empty(); }
  SpecularLobe lobe_at(double x_mm, double y_mm) const;
  // Upper bound of the height within skip_mm(level) of (x, y).
  float max_near(int level, double x_mm, double y_mm) const;
  double skip_mm(int level) const { return spec_.cell_mm * static_cast<double>(1 << level); }
  int top_level() const { return static_cast<int>(pyramid_.levels.size()) - 1; }

  // Bilinear sample of any grid of this field's shape (CV_32FC1).
  float sample(const cv::Mat& grid, double x_mm, double y_mm, float outside) const;

 private:
  GridSpec spec_;
  cv::Mat height_;
  cv::Mat albedo_;
  MaterialMap materials_;
  MaxPyramid pyramid_;
  float max_height_ = 0.0F;
  float min_height_ = 0.0F;
};

// Rasterises a scene over the given area; parallel over rows.
HeightField rasterize(const Scene& scene, const GridSpec& spec);

}  // namespace horizon::sim
