#include "horizon/sim/height_field.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace horizon::sim {

namespace {

cv::Mat max_pool(const cv::Mat& grid) {
  cv::Mat pooled((grid.rows + 1) / 2, (grid.cols + 1) / 2, CV_32FC1);
  for (int r = 0; r < pooled.rows; ++r) {
    const float* upper = grid.ptr<float>(2 * r);
    const float* lower = grid.ptr<float>(std::min(2 * r + 1, grid.rows - 1));
    float* out = pooled.ptr<float>(r);
    for (int c = 0; c < pooled.cols; ++c) {
      const int c1 = std::min(2 * c + 1, grid.cols - 1);
      out[c] = std::max(std::max(upper[2 * c], upper[c1]), std::max(lower[2 * c], lower[c1]));
    }
  }
  return pooled;
}

// Dilating each level by one block makes it bound every cell within a block's width.
MaxPyramid make_pyramid(const cv::Mat& height) {
  MaxPyramid pyramid;
  cv::Mat raw = height;
  while (true) {
    cv::Mat level;
    cv::dilate(raw, level, cv::Mat::ones(3, 3, CV_8U), cv::Point(-1, -1), 1, cv::BORDER_REPLICATE);
    pyramid.levels.push_back(level);
    if (raw.rows <= 2 && raw.cols <= 2) {
      break;
    }
    raw = max_pool(raw);
  }
  return pyramid;
}

}  // namespace

HeightField::HeightField(GridSpec spec, cv::Mat height_mm, cv::Mat albedo, MaterialMap materials)
    : spec_(spec),
      height_(std::move(height_mm)),
      albedo_(std::move(albedo)),
      materials_(std::move(materials)) {
  CV_Assert(materials_.index.empty() || materials_.index.size() == height_.size());
  CV_Assert(height_.type() == CV_32FC1 && albedo_.type() == CV_32FC1);
  CV_Assert(height_.size() == albedo_.size());
  double low = 0.0;
  double high = 0.0;
  cv::minMaxLoc(height_, &low, &high);
  // Outside the grid the height is 0, so the bounds include it.
  min_height_ = static_cast<float>(std::min(low, 0.0));
  max_height_ = static_cast<float>(std::max(high, 0.0));
  pyramid_ = make_pyramid(height_);
}

float HeightField::sample(const cv::Mat& grid, double x_mm, double y_mm, float outside) const {
  const double fc = (x_mm - spec_.area_mm.x) / spec_.cell_mm - 0.5;
  const double fr = (spec_.area_mm.y + spec_.area_mm.height - y_mm) / spec_.cell_mm - 0.5;
  if (!(fc >= 0.0 && fr >= 0.0 && fc <= grid.cols - 1 && fr <= grid.rows - 1)) {
    return outside;
  }
  const int c0 = std::min(static_cast<int>(fc), grid.cols - 2);
  const int r0 = std::min(static_cast<int>(fr), grid.rows - 2);
  const float wc = static_cast<float>(fc - c0);
  const float wr = static_cast<float>(fr - r0);
  const float* top = grid.ptr<float>(r0) + c0;
  const float* bottom = grid.ptr<float>(r0 + 1) + c0;
  const float upper = top[0] + wc * (top[1] - top[0]);
  const float lower = bottom[0] + wc * (bottom[1] - bottom[0]);
  return upper + wr * (lower - upper);
}

float HeightField::height_at(double x_mm, double y_mm) const {
  return sample(height_, x_mm, y_mm, 0.0F);
}

float HeightField::albedo_at(double x_mm, double y_mm) const {
  const cv::Rect2d& a = spec_.area_mm;
  const double half = 0.5 * spec_.cell_mm;
  const double x = std::clamp(x_mm, a.x + half, a.x + a.width - half);
  const double y = std::clamp(y_mm, a.y + half, a.y + a.height - half);
  return sample(albedo_, x, y, 0.0F);
}

cv::Vec3f HeightField::normal_at(double x_mm, double y_mm) const {
  const double d = spec_.cell_mm;
  const float dhdx =
      (height_at(x_mm + d, y_mm) - height_at(x_mm - d, y_mm)) / static_cast<float>(2 * d);
  const float dhdy =
      (height_at(x_mm, y_mm + d) - height_at(x_mm, y_mm - d)) / static_cast<float>(2 * d);
  return cv::normalize(cv::Vec3f(-dhdx, -dhdy, 1.0F));
}

bool HeightField::contains(double x_mm, double y_mm) const {
  return spec_.area_mm.contains(cv::Point2d(x_mm, y_mm));
}

SpecularLobe HeightField::lobe_at(double x_mm, double y_mm) const {
  if (materials_.index.empty()) {
    return {};
  }
  // Nearest cell: materials do not blend (a coin's edge is metal or foam).
  const cv::Mat& index = materials_.index;
  const int c =
      std::clamp(static_cast<int>((x_mm - spec_.area_mm.x) / spec_.cell_mm), 0, index.cols - 1);
  const int r =
      std::clamp(static_cast<int>((spec_.area_mm.y + spec_.area_mm.height - y_mm) / spec_.cell_mm),
                 0, index.rows - 1);
  return materials_.lobes[index.at<std::uint8_t>(r, c)];
}

float HeightField::max_near(int level, double x_mm, double y_mm) const {
  const cv::Mat& blocks = pyramid_.levels[static_cast<std::size_t>(level)];
  const double fc = (x_mm - spec_.area_mm.x) / spec_.cell_mm;
  const double fr = (spec_.area_mm.y + spec_.area_mm.height - y_mm) / spec_.cell_mm;
  // Off the grid, cells near its edge may still be within reach.
  if (!(fc >= 0.0 && fr >= 0.0 && fc < height_.cols && fr < height_.rows)) {
    return max_height_;
  }
  const int c = static_cast<int>(fc) >> level;
  const int r = static_cast<int>(fr) >> level;
  return blocks.at<float>(r, c);
}

}  // namespace horizon::sim
