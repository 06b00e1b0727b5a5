#include "horizon/pipeline/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace horizon::pipeline {
namespace {

cv::Mat to_8bit(const cv::Mat& image) {
  if (image.depth() == CV_8U)
    return image;
  double max_value = 0.0;
  cv::minMaxLoc(image, nullptr, &max_value);
  cv::Mat out;
  image.convertTo(out, CV_8U, max_value > 0 ? 255.0 / max_value : 1.0);
  return out;
}

// The detector's cost grows with the image, and a board seen at a megapixel is
// still found reliably, so detection runs on a copy of about a megapixel and
// only the sub-pixel refinement at full resolution.
constexpr double kDetectionPixels = 1.2e6;

std::vector<cv::Point2f> detect_corners(const cv::Mat& gray, const CheckerboardSpec& board) {
  const double scale =
      std::min(1.0, std::sqrt(kDetectionPixels / static_cast<double>(gray.total())));
  cv::Mat small = gray;
  if (scale < 1.0)
    cv::resize(gray, small, cv::Size(), scale, scale, cv::INTER_AREA);
  std::vector<cv::Point2f> corners;
  const int flags = cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE;
  if (!cv::findChessboardCorners(small, {board.inner_cols, board.inner_rows}, corners, flags)) {
    return {};
  }
  for (auto& corner : corners) {
    // Pixel centres sit at integer coordinates, so scaling is about -0.5.
    corner =
        (corner + cv::Point2f(0.5f, 0.5f)) / static_cast<float>(scale) - cv::Point2f(0.5f, 0.5f);
  }
  return corners;
}

std::vector<cv::Point2f> find_corners(const cv::Mat& gray, const CheckerboardSpec& board) {
  std::vector<cv::Point2f> corners = detect_corners(gray, board);
  if (corners.empty()) {
    throw GeometryError("checkerboard with " + std::to_string(board.inner_cols) + "x" +
                        std::to_string(board.inner_rows) +
                        " inner corners not found in the checkerboard image: check that the "
                        "whole board is in view, flat and evenly lit, and that inner_corners "
                        "in session.json matches the printed board");
  }
  // The refinement window must stay inside one square: a quarter of the
  // smallest corner spacing, at least the classic 5 px.
  const double spacing = cv::norm(corners[1] - corners[0]);
  const int half_window = std::max(5, static_cast<int>(spacing / 4.0));
  cv::cornerSubPix(gray, corners, cv::Size(half_window, half_window), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, 50, 1e-3));
  return corners;
}

float sign(float v) {
  return v < 0.0f ? -1.0f : 1.0f;
}

// OpenCV returns the corners row by row, but which board corner comes first
// depends on the board's orientation in the image. World x must run to the
// image right and y to the image top, so the grid axes are matched to the
// image axes by their directions.
std::vector<cv::Point2f> world_corners(const std::vector<cv::Point2f>& px,
                                       const CheckerboardSpec& board) {
  const int cols = board.inner_cols;
  const cv::Point2f along_col = px[1] - px[0];     // grid index c increases
  const cv::Point2f along_row = px[cols] - px[0];  // grid index r increases
  const bool c_is_horizontal = std::abs(along_col.x) >= std::abs(along_col.y);
  const float c0 = 0.5f * static_cast<float>(cols - 1);
  const float r0 = 0.5f * static_cast<float>(board.inner_rows - 1);
  const auto s = static_cast<float>(board.square_mm);
  std::vector<cv::Point2f> world(px.size());
  for (int r = 0; r < board.inner_rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const float gc = (static_cast<float>(c) - c0) * s;
      const float gr = (static_cast<float>(r) - r0) * s;
      cv::Point2f w;
      if (c_is_horizontal) {
        w = {gc * sign(along_col.x), -gr * sign(along_row.y)};
      } else {
        w = {gr * sign(along_row.x), -gc * sign(along_col.y)};
      }
      world[static_cast<size_t>(r * cols + c)] = w;
    }
  }
  return world;
}

double rms_residual_mm(const cv::Matx33d& h, const std::vector<cv::Point2f>& px,
                       const std::vector<cv::Point2f>& world) {
  double sum = 0.0;
  for (size_t i = 0; i < px.size(); ++i) {
    const cv::Point2d mapped = pixel_to_world(h, px[i].x, px[i].y);
    const double dx = mapped.x - world[i].x;
    const double dy = mapped.y - world[i].y;
    sum += dx * dx + dy * dy;
  }
  return std::sqrt(sum / static_cast<double>(px.size()));
}

void check_invertible(const cv::Matx33d& h) {
  for (int i = 0; i < 9; ++i) {
    if (!std::isfinite(h.val[i]))
      throw GeometryError("homography has a non-finite entry");
  }
  const double scale = cv::norm(h);
  if (std::abs(cv::determinant(h)) <= 1e-12 * scale * scale * scale) {
    throw GeometryError("homography is singular: it cannot map pixels to the target plane");
  }
}

}  // namespace

PlaneGeometry fit_checkerboard(const cv::Mat& image, const CheckerboardSpec& board,
                               const GeometryParams& params) {
  // OpenCV's detector needs more than two inner corners each way.
  if (board.inner_cols < 3 || board.inner_rows < 3 || board.square_mm <= 0) {
    throw GeometryError("checkerboard needs at least 3x3 inner corners and a positive square size");
  }
  const cv::Mat gray = to_8bit(image);
  const std::vector<cv::Point2f> px = find_corners(gray, board);
  const std::vector<cv::Point2f> world = world_corners(px, board);
  const cv::Mat h = cv::findHomography(px, world, 0);
  if (h.empty())
    throw GeometryError("checkerboard corners are degenerate: no homography fits");
  PlaneGeometry geometry;
  geometry.px_to_mm = cv::Matx33d(h);
  geometry.rms_mm = rms_residual_mm(geometry.px_to_mm, px, world);
  geometry.corners = static_cast<int>(px.size());
  if (geometry.rms_mm > params.max_rms_mm) {
    throw GeometryError("checkerboard fit residual " + std::to_string(geometry.rms_mm) +
                        " mm is above the limit of " + std::to_string(params.max_rms_mm) +
                        " mm: the board may be bent, not flat on the target plane, or blurred");
  }
  return geometry;
}

PlaneGeometry explicit_geometry(const cv::Matx33d& px_to_mm) {
  check_invertible(px_to_mm);
  PlaneGeometry geometry;
  geometry.px_to_mm = px_to_mm;
  return geometry;
}

cv::Mat world_positions(const cv::Matx33d& px_to_mm, cv::Size size) {
  cv::Mat out(size, CV_32FC2);
  cv::parallel_for_(cv::Range(0, size.height), [&](const cv::Range& rows) {
    for (int row = rows.start; row < rows.end; ++row) {
      auto* dst = out.ptr<cv::Vec2f>(row);
      for (int col = 0; col < size.width; ++col) {
        const cv::Point2d p = pixel_to_world(px_to_mm, col, row);
        dst[col] = {static_cast<float>(p.x), static_cast<float>(p.y)};
      }
    }
  });
  return out;
}

}  // namespace horizon::pipeline
