// The height field fitted to the normals, the ridges and the shadows
// (height_field.hpp), on boxes whose shadows are cast exactly: seen from
// above the walls are invisible, so every step's height comes from the
// shadows alone.

#include "horizon/pipeline/height_field.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "analytic_bench.hpp"
#include "horizon/pipeline/geometry.hpp"

namespace horizon::pipeline {
namespace {

constexpr double kMmPerPx = 0.1;
const cv::Size kSize(220, 220);

struct Box {
  cv::Rect pixels;
  float height_mm;
};

cv::Mat heights_of(const std::vector<Box>& boxes) {
  cv::Mat h = cv::Mat::zeros(kSize, CV_32FC1);
  for (const Box& box : boxes)
    h(box.pixels).setTo(box.height_mm);
  return h;
}

// Flat normals everywhere: a camera looking down sees the tops and the ground.
NormalMaps flat_normals() {
  NormalMaps n;
  n.normals = cv::Mat(kSize, CV_32FC3, cv::Scalar(0, 0, 1));
  n.valid = cv::Mat(kSize, CV_8UC1, cv::Scalar(255));
  return n;
}

cv::Vec3d lamp_at(double azimuth_deg, double elevation_deg, double distance_mm = 600.0) {
  const double a = azimuth_deg * std::numbers::pi / 180.0;
  const double e = elevation_deg * std::numbers::pi / 180.0;
  return {distance_mm * std::cos(e) * std::sin(a), distance_mm * std::cos(e) * std::cos(a),
          distance_mm * std::sin(e)};
}

// Which pixels the heights shadow from the lamp: marched toward it in
// quarter-pixel steps, each sample the nearest pixel's height.
cv::Mat cast_by(const cv::Mat& height, const cv::Vec3d& lamp_mm, const cv::Matx33d& px_to_mm) {
  cv::Mat shadow = cv::Mat::zeros(kSize, CV_8UC1);
  for (int row = 0; row < kSize.height; ++row) {
    for (int col = 0; col < kSize.width; ++col) {
      const cv::Point2d p = pixel_to_world(px_to_mm, col, row);
      const double h0 = height.at<float>(row, col);
      const cv::Vec2d run(lamp_mm[0] - p.x, lamp_mm[1] - p.y);
      const double horizontal = std::hypot(run[0], run[1]);
      const double slope = (lamp_mm[2] - h0) / horizontal;
      // World +y is image up: the pixel step toward the lamp flips y.
      const cv::Vec2d step_px(run[0] / horizontal * 0.25, -run[1] / horizontal * 0.25);
      for (int k = 1; k < 4 * 80; ++k) {
        const int c = static_cast<int>(std::lround(col + step_px[0] * k));
        const int r = static_cast<int>(std::lround(row + step_px[1] * k));
        if (c < 0 || r < 0 || c >= kSize.width || r >= kSize.height)
          break;
        if (height.at<float>(r, c) > h0 + slope * 0.25 * k * kMmPerPx) {
          shadow.at<std::uint8_t>(row, col) = 255;
          break;
        }
      }
    }
  }
  return shadow;
}

LampShadows shadows_of(const cv::Mat& shadow) {
  LampShadows s;
  s.ratio = cv::Mat(kSize, CV_32FC1, cv::Scalar(1.0));
  s.ratio.setTo(0.1, shadow);
  s.shadow = shadow.clone();
  s.cast = shadow.clone();
  s.attached = cv::Mat::zeros(kSize, CV_8UC1);
  s.valid = cv::Mat(kSize, CV_8UC1, cv::Scalar(255));
  return s;
}

// The eight compass lamps at 45 degrees, their exact shadows, their ridges.
struct Capture {
  std::vector<LampShadows> shadows;
  std::vector<cv::Vec3d> lamps;
  std::vector<LampRidges> ridges;
};

Capture compass_capture(const cv::Mat& height, const cv::Matx33d& px_to_mm) {
  Capture capture;
  for (int k = 0; k < 8; ++k) {
    capture.lamps.push_back(lamp_at(45.0 * k, 45.0));
    capture.shadows.push_back(shadows_of(cast_by(height, capture.lamps.back(), px_to_mm)));
    capture.ridges.push_back(find_ridges(capture.shadows.back(), capture.lamps.back(), px_to_mm));
  }
  return capture;
}

HeightField fit_capture(const NormalMaps& normals, const Capture& capture,
                        const cv::Matx33d& px_to_mm) {
  return fit_height_field(normals, capture.ridges, capture.shadows, capture.lamps, px_to_mm);
}

double median_in(const cv::Mat& values, const cv::Mat& mask) {
  std::vector<float> v;
  for (int r = 0; r < values.rows; ++r)
    for (int c = 0; c < values.cols; ++c)
      if (mask.at<std::uint8_t>(r, c))
        v.push_back(values.at<float>(r, c));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

double iou(const cv::Mat& a, const cv::Mat& b) {
  const double both = cv::countNonZero(a & b), either = cv::countNonZero(a | b);
  return either == 0 ? 1.0 : both / either;
}

cv::Mat inside(const cv::Rect& r) {
  cv::Mat m = cv::Mat::zeros(kSize, CV_8UC1);
  m(r).setTo(255);
  return m;
}

TEST(HeightField, ABoxInvisibleToTheNormalsGetsItsHeightFromTheShadowsWithSharpWalls) {
  const cv::Matx33d px_to_mm = testing::test_homography(kSize, kMmPerPx);
  const Box box{cv::Rect(95, 95, 30, 30), 3.0F};
  const cv::Mat truth = heights_of({box});
  const HeightField fit = fit_capture(flat_normals(), compass_capture(truth, px_to_mm), px_to_mm);
  ASSERT_EQ(fit.height_mm.size(), kSize);
  EXPECT_GT(fit.anchors, 0);
  // The top within 5 % of 3 mm; the ground within 0.05 mm of 0.
  EXPECT_NEAR(median_in(fit.height_mm, inside(cv::Rect(100, 100, 20, 20))), 3.0, 0.15);
  EXPECT_NEAR(median_in(fit.height_mm, ~inside(cv::Rect(80, 80, 60, 60))), 0.0, 0.05);
  // The walls stand: two pixels outside the box the ground is below 10 % of
  // the height, two pixels inside the top above 90 %.
  for (const int row : {100, 110, 120}) {
    EXPECT_LT(fit.height_mm.at<float>(row, box.pixels.x - 2), 0.3) << "row " << row;
    EXPECT_LT(fit.height_mm.at<float>(row, box.pixels.br().x + 1), 0.3) << "row " << row;
    EXPECT_GT(fit.height_mm.at<float>(row, box.pixels.x + 2), 2.7) << "row " << row;
    EXPECT_GT(fit.height_mm.at<float>(row, box.pixels.br().x - 3), 2.7) << "row " << row;
  }
}

TEST(HeightField, AShadowFallingOnALowerTopMeasuresFromThatTop) {
  // A 5 mm tower on a 2 mm base wide enough to catch the tower's shadows: the
  // ridges of the tower are 3 mm over the base, which the fit must add to the
  // base's own 2 mm over the ground (the paper's rule reads 3 mm above the plane).
  const cv::Matx33d px_to_mm = testing::test_homography(kSize, kMmPerPx);
  const Box base{cv::Rect(40, 40, 140, 140), 2.0F};
  const Box tower{cv::Rect(100, 100, 20, 20), 5.0F};
  const cv::Mat truth = heights_of({base, tower});
  const HeightField fit = fit_capture(flat_normals(), compass_capture(truth, px_to_mm), px_to_mm);
  EXPECT_NEAR(median_in(fit.height_mm, inside(cv::Rect(104, 104, 12, 12))), 5.0, 0.25);
  EXPECT_NEAR(median_in(fit.height_mm, inside(cv::Rect(50, 50, 30, 30))), 2.0, 0.1);
  EXPECT_NEAR(median_in(fit.height_mm, inside(cv::Rect(0, 0, 30, 30))), 0.0, 0.05);
}

TEST(HeightField, ShadowsAtLightsNeverCapturedMatchTheTruesWithinIoU90) {
  // What the height field is for: lights between the eight azimuths and at
  // other elevations, here 22.5 degrees off the compass points.
  const cv::Matx33d px_to_mm = testing::test_homography(kSize, kMmPerPx);
  const cv::Mat truth = heights_of({{cv::Rect(60, 60, 30, 50), 3.0F},
                                    {cv::Rect(130, 120, 40, 25), 2.0F},
                                    {cv::Rect(70, 150, 20, 20), 4.0F}});
  const HeightField fit = fit_capture(flat_normals(), compass_capture(truth, px_to_mm), px_to_mm);
  for (const double azimuth : {22.5, 112.5, 202.5, 292.5}) {
    for (const double elevation : {30.0, 50.0}) {
      const cv::Vec3d lamp = lamp_at(azimuth, elevation);
      EXPECT_GE(iou(cast_by(fit.height_mm, lamp, px_to_mm), cast_by(truth, lamp, px_to_mm)), 0.9)
          << "light at azimuth " << azimuth << ", elevation " << elevation;
    }
  }
}

TEST(HeightField, AShadowMisreadOnADarkTopIsDeniedByTheOtherLampsLight) {
  // A polished top looks dark under the N lamp and is read as shadow from
  // its northern edge on: a ridge there as tall as the whole top is long
  // (2 mm over 40 px at 45 degrees would be 4 mm). The other lamps lit the
  // ground just past the box's own shadows, which caps its edge near 2 mm:
  // the misread ridge is left out.
  const cv::Matx33d px_to_mm = testing::test_homography(kSize, kMmPerPx);
  const Box box{cv::Rect(90, 90, 40, 40), 2.0F};
  const cv::Mat truth = heights_of({box});
  Capture capture = compass_capture(truth, px_to_mm);
  cv::Mat misread = capture.shadows[0].shadow.clone();
  misread(cv::Rect(90, 91, 40, 39)).setTo(255);  // the top south of its first row
  capture.shadows[0] = shadows_of(misread);
  capture.ridges[0] = find_ridges(capture.shadows[0], capture.lamps[0], px_to_mm);
  const HeightField capped = fit_capture(flat_normals(), capture, px_to_mm);
  const double top = median_in(capped.height_mm, inside(cv::Rect(95, 95, 30, 30)));
  EXPECT_GT(capped.denied, 0);
  EXPECT_NEAR(top, 2.0, 0.1);
  // Without the other lamps' light the misread ridge lifts the top by a
  // quarter of its height or more.
  const HeightField uncapped = fit_height_field(flat_normals(), capture.ridges, {}, {}, px_to_mm);
  EXPECT_GT(median_in(uncapped.height_mm, inside(cv::Rect(95, 95, 30, 30))), 2.5);
}

TEST(HeightField, WithoutRidgesItIsTheNormalsIntegrated) {
  // A slope of 0.1 along x from the normals alone: the fit is the plane (up
  // to the constant), so a relief without walls is no worse than integration.
  const cv::Matx33d px_to_mm = testing::test_homography(kSize, kMmPerPx);
  NormalMaps n = flat_normals();
  n.normals.setTo(cv::Scalar(-0.1 / std::sqrt(1.01), 0, 1 / std::sqrt(1.01)));
  const HeightField fit = fit_height_field(n, {}, {}, {}, px_to_mm);
  EXPECT_EQ(fit.anchors, 0);
  const double per_px = fit.height_mm.at<float>(110, 150) - fit.height_mm.at<float>(110, 50);
  EXPECT_NEAR(per_px / 100.0, 0.1 * kMmPerPx, 0.002 * kMmPerPx);
}

TEST(HeightField, RidgesOfAnotherSizeAreRefused) {
  const cv::Matx33d px_to_mm = testing::test_homography(kSize, kMmPerPx);
  LampRidges small;
  small.ridge = cv::Mat::zeros(10, 10, CV_8UC1);
  small.height_mm = cv::Mat::zeros(10, 10, CV_32FC1);
  small.end_px = cv::Mat::zeros(10, 10, CV_32FC2);
  EXPECT_THROW(fit_height_field(flat_normals(), {small}, {}, {}, px_to_mm), std::invalid_argument);
}

}  // namespace
}  // namespace horizon::pipeline
