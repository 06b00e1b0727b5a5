#include "horizon/pipeline/integrate.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>

#include "analytic_bench.hpp"
#include "horizon/pipeline/geometry.hpp"

namespace horizon::pipeline {
namespace {

using Surface = std::function<double(double x, double y)>;
using Gradient = std::function<cv::Vec2d(double x, double y)>;

double deg(double rad) {
  return rad * 180.0 / std::numbers::pi;
}

// The sim's grid: 0.1 mm per pixel unless given, origin at the centre, rows southward.
cv::Matx33d sim_homography(cv::Size size, double mm_per_px = 0.1) {
  return testing::test_homography(size, mm_per_px);
}

// The same grid turned by `degrees` about the image centre (a board laid askew).
cv::Matx33d rotated_homography(cv::Size size, double degrees, double mm_per_px = 0.1) {
  const double a = degrees * std::numbers::pi / 180.0;
  const cv::Matx33d turn(std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1);
  return turn * sim_homography(size, mm_per_px);
}

cv::Mat normals_of(const Gradient& gradient, cv::Size size, const cv::Matx33d& h) {
  cv::Mat normals(size, CV_32FC3);
  for (int r = 0; r < size.height; ++r) {
    for (int c = 0; c < size.width; ++c) {
      const cv::Point2d p = pixel_to_world(h, c, r);
      const cv::Vec2d g = gradient(p.x, p.y);
      normals.at<cv::Vec3f>(r, c) = cv::normalize(cv::Vec3d(-g[0], -g[1], 1.0));
    }
  }
  return normals;
}

cv::Mat heights_of(const Surface& surface, cv::Size size, const cv::Matx33d& h) {
  cv::Mat height(size, CV_32FC1);
  for (int r = 0; r < size.height; ++r) {
    for (int c = 0; c < size.width; ++c) {
      const cv::Point2d p = pixel_to_world(h, c, r);
      height.at<float>(r, c) = static_cast<float>(surface(p.x, p.y));
    }
  }
  return height;
}

cv::Mat all_valid(cv::Size size) {
  return cv::Mat(size, CV_8UC1, cv::Scalar(255));
}

// Least-squares plane h = a x + b y + c over the whole map, in world mm.
cv::Vec3d fit_plane(const cv::Mat& height, const cv::Matx33d& h) {
  cv::Mat a(static_cast<int>(height.total()), 3, CV_64FC1), b(a.rows, 1, CV_64FC1);
  int i = 0;
  for (int r = 0; r < height.rows; ++r) {
    for (int c = 0; c < height.cols; ++c, ++i) {
      const cv::Point2d p = pixel_to_world(h, c, r);
      a.at<double>(i, 0) = p.x;
      a.at<double>(i, 1) = p.y;
      a.at<double>(i, 2) = 1.0;
      b.at<double>(i) = height.at<float>(r, c);
    }
  }
  cv::Mat x;
  cv::solve(a, b, x, cv::DECOMP_SVD);
  return {x.at<double>(0), x.at<double>(1), x.at<double>(2)};
}

// RMS of the difference after removing each map's mean.
double rms_difference(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat d = a - b;
  d -= cv::mean(d)[0];
  return std::sqrt(cv::mean(d.mul(d))[0]);
}

// Odd sizes on purpose: the DCT needs even ones, so the solver pads.
const cv::Size kGrid{161, 121};

TEST(IntegrateNormals, TiltedPlaneComesOutAsThePlane) {
  const cv::Matx33d h = sim_homography(kGrid);
  const cv::Mat normals = normals_of([](double, double) { return cv::Vec2d(0.2, -0.1); }, kGrid, h);
  const cv::Mat height = integrate_normals(normals, all_valid(kGrid), h);
  ASSERT_EQ(height.type(), CV_32FC1);
  ASSERT_EQ(height.size(), kGrid);
  EXPECT_NEAR(cv::mean(height)[0], 0.0, 1e-5);
  const cv::Vec3d plane = fit_plane(height, h);
  EXPECT_NEAR(plane[0], 0.2, 1e-4);   // dh/dx, mm per mm
  EXPECT_NEAR(plane[1], -0.1, 1e-4);  // dh/dy
  // Eastward uphill: heights grow with the column; northward downhill: they
  // grow with the row (rows run south).
  EXPECT_GT(height.at<float>(60, 160), height.at<float>(60, 0) + 3.0f);
  EXPECT_GT(height.at<float>(120, 80), height.at<float>(0, 80) + 1.0f);
  const cv::Mat truth = heights_of([](double x, double y) { return 0.2 * x - 0.1 * y; }, kGrid, h);
  EXPECT_LT(rms_difference(height, truth), 1e-3);
}

TEST(IntegrateNormals, UsesTheHomographysAxesWhenTheBoardIsTurned) {
  const cv::Matx33d h = rotated_homography(kGrid, 30.0);
  const cv::Mat normals = normals_of([](double, double) { return cv::Vec2d(0.2, -0.1); }, kGrid, h);
  const cv::Vec3d plane = fit_plane(integrate_normals(normals, all_valid(kGrid), h), h);
  EXPECT_NEAR(plane[0], 0.2, 1e-4);
  EXPECT_NEAR(plane[1], -0.1, 1e-4);
}

// A Gaussian bump 1.5 mm tall (sigma 1.5 mm), off centre to the north-east so
// that a flipped axis would show.
double bump(double x, double y) {
  const double dx = x - 2.0, dy = y - 1.5;
  return 1.5 * std::exp(-(dx * dx + dy * dy) / (2.0 * 1.5 * 1.5));
}

cv::Vec2d bump_gradient(double x, double y) {
  const double b = bump(x, y);
  return {-b * (x - 2.0) / (1.5 * 1.5), -b * (y - 1.5) / (1.5 * 1.5)};
}

TEST(IntegrateNormals, RecoversAGaussianBumpRightSideUp) {
  const cv::Size size{321, 241};  // 16 x 12 mm at 0.05 mm per pixel
  const cv::Matx33d h = sim_homography(size, 0.05);
  const cv::Mat height = integrate_normals(normals_of(bump_gradient, size, h), all_valid(size), h);
  const cv::Mat truth = heights_of(bump, size, h);
  EXPECT_LT(rms_difference(height, truth) / 1.5, 1e-3);  // measured 2e-5

  cv::Point peak;
  cv::minMaxLoc(height, nullptr, nullptr, nullptr, &peak);
  const cv::Point2d at = pixel_to_world(h, peak.x, peak.y);
  EXPECT_NEAR(at.x, 2.0, 0.1);
  EXPECT_NEAR(at.y, 1.5, 0.1);
  EXPECT_GT(height.at<float>(peak) - height.at<float>(size.height - 1, 0), 1.4f);
}

TEST(IntegrateNormals, UntrustedPixelsAreFlat) {
  const cv::Matx33d h = sim_homography(kGrid);
  const cv::Mat normals = normals_of([](double, double) { return cv::Vec2d(0.3, 0.3); }, kGrid, h);
  const cv::Mat height = integrate_normals(normals, cv::Mat::zeros(kGrid, CV_8UC1), h);
  double lo = 0, hi = 0;
  cv::minMaxLoc(height, &lo, &hi);
  EXPECT_LT(std::max(std::abs(lo), std::abs(hi)), 1e-6);
}

TEST(IntegrateNormals, ClampsWallsAndIgnoresBrokenNormals) {
  const cv::Matx33d h = sim_homography(kGrid);
  // Every normal horizontal, facing east: a wall falling eastward, clamped to 80 degrees.
  cv::Mat normals(kGrid, CV_32FC3, cv::Scalar(1.0f, 0.0f, 0.0f));
  normals.at<cv::Vec3f>(10, 10) = {NAN, 0.0f, 1.0f};
  normals.at<cv::Vec3f>(20, 20) = {0.0f, 0.0f, 0.0f};
  cv::Mat valid = all_valid(kGrid);
  const cv::Mat height = integrate_normals(normals, valid, h);
  ASSERT_TRUE(cv::checkRange(height));
  const cv::Vec3d plane = fit_plane(height, h);
  EXPECT_NEAR(plane[0], -std::tan(80.0 * std::numbers::pi / 180.0), 0.01);
  EXPECT_NEAR(plane[1], 0.0, 0.01);
}

TEST(IntegrateNormals, RejectsTheWrongTypes) {
  const cv::Matx33d h = sim_homography(kGrid);
  EXPECT_THROW(integrate_normals(cv::Mat(kGrid, CV_32FC1), cv::Mat(), h), std::invalid_argument);
  EXPECT_THROW(integrate_normals(cv::Mat(kGrid, CV_32FC3), cv::Mat(10, 10, CV_8UC1), h),
               std::invalid_argument);
  EXPECT_THROW(horizons_from_heights(cv::Mat(kGrid, CV_64FC1), h), std::invalid_argument);
}

// Pixel steps toward N, NE, E, SE, S, SW, W, NW on the sim's grid (rows southward).
const std::array<cv::Point, 8> kToward{
    {{0, -1}, {1, -1}, {1, 0}, {1, 1}, {0, 1}, {-1, 1}, {-1, 0}, {-1, -1}}};

TEST(IntegrateHorizonsFromHeights, AThinPillarShadowsAlongEachDirection) {
  const cv::Size size{201, 201};
  const cv::Matx33d h = sim_homography(size);
  cv::Mat height = cv::Mat::zeros(size, CV_32FC1);
  const cv::Point pillar{100, 100};
  height.at<float>(pillar) = 5.0f;
  const std::array<cv::Mat, 8> horizons = horizons_from_heights(height, h);
  for (std::size_t k = 0; k < 8; ++k) {
    ASSERT_EQ(horizons[k].type(), CV_32FC1);
    for (int t = 1; t <= 90; t += 7) {
      const cv::Point p = pillar - t * kToward[k];  // the pillar lies toward azimuth 45k from p
      const double d_mm = 0.1 * t * std::hypot(kToward[k].x, kToward[k].y);
      EXPECT_NEAR(horizons[k].at<float>(p), deg(std::atan(5.0 / d_mm)), 0.01)
          << "direction " << k << " at " << t << " px";
      for (std::size_t other = 0; other < 8; ++other) {
        if (other != k) {
          EXPECT_EQ(horizons[other].at<float>(p), 0.0f) << "direction " << other;
        }
      }
    }
  }
}

double max_error_in(const cv::Mat& horizon, const cv::Rect& roi, double expected) {
  cv::Mat err = cv::abs(horizon(roi) - expected);
  double worst = 0;
  cv::minMaxLoc(err, nullptr, &worst);
  return worst;
}

TEST(IntegrateHorizonsFromHeights, ATiltedPlaneRisesAtItsSlopeUphillOnly) {
  const cv::Size size{161, 121};
  const cv::Matx33d h = sim_homography(size);
  const double slope = std::tan(30.0 * std::numbers::pi / 180.0);  // rising northward
  const std::array<cv::Mat, 8> horizons =
      horizons_from_heights(heights_of([&](double, double y) { return slope * y; }, size, h), h);
  const cv::Rect below_top(0, 1, size.width, size.height - 1);
  const cv::Rect inner(1, 1, size.width - 2, size.height - 2);
  const double diagonal = deg(std::atan(slope * std::cos(std::numbers::pi / 4)));
  EXPECT_LT(max_error_in(horizons[0], below_top, 30.0), 0.01);  // N
  EXPECT_LT(max_error_in(horizons[1], inner, diagonal), 0.01);  // NE
  EXPECT_LT(max_error_in(horizons[7], inner, diagonal), 0.01);  // NW
  for (std::size_t k : {2, 3, 4, 5, 6})                         // E, SE, S, SW, W: level or down
    EXPECT_LT(max_error_in(horizons[k], cv::Rect({}, size), 0.0), 1e-6) << "direction " << k;
  // Nothing lies ahead of the top row toward the north.
  EXPECT_LT(max_error_in(horizons[0], cv::Rect(0, 0, size.width, 1), 0.0), 1e-6);
}

TEST(IntegrateHorizonsFromHeights, AStepEdgeShadowsTheLowSide) {
  const cv::Size size{161, 121};
  const cv::Matx33d h = sim_homography(size);
  const cv::Mat height = heights_of([](double x, double) { return x > 1.0 ? 2.0 : 0.0; }, size, h);
  const std::array<cv::Mat, 8> horizons = horizons_from_heights(height, h);
  int first_high = 0;
  while (height.at<float>(0, first_high) == 0.0f)
    ++first_high;
  for (int c = 0; c < size.width; ++c) {
    const double expected_e = c < first_high ? deg(std::atan(2.0 / (0.1 * (first_high - c)))) : 0;
    EXPECT_NEAR(horizons[2].at<float>(60, c), expected_e, 0.01) << "column " << c;
    EXPECT_EQ(horizons[6].at<float>(60, c), 0.0f) << "column " << c;
  }
  // Toward the NE from the low side the edge is sqrt(2) farther per column.
  const int c = first_high - 10;
  EXPECT_NEAR(horizons[1].at<float>(60, c), deg(std::atan(2.0 / (0.1 * 10 * std::sqrt(2.0)))),
              0.01);
}

TEST(IntegrateHorizonsFromHeights, FollowsTheAzimuthOnATurnedGrid) {
  // At 20 degrees the lines run between pixel centres; heights interpolated
  // across them keep a plane exact.
  const cv::Size size{161, 121};
  const cv::Matx33d h = rotated_homography(size, 20.0);
  const double slope = std::tan(30.0 * std::numbers::pi / 180.0);
  const std::array<cv::Mat, 8> horizons =
      horizons_from_heights(heights_of([&](double, double y) { return slope * y; }, size, h), h);
  const cv::Rect inner(20, 20, size.width - 40, size.height - 40);
  for (std::size_t k = 0; k < 8; ++k) {
    const double rise = slope * std::cos(static_cast<double>(k) * std::numbers::pi / 4);
    EXPECT_LT(max_error_in(horizons[k], inner, deg(std::atan(std::max(0.0, rise)))), 0.01)
        << "direction " << k;
  }
}

TEST(IntegrateBaseline, IntegratedBumpCastsNearlyTheTrueHorizons) {
  const cv::Size size{321, 241};
  const cv::Matx33d h = sim_homography(size, 0.05);
  const cv::Mat height = integrate_normals(normals_of(bump_gradient, size, h), all_valid(size), h);
  const std::array<cv::Mat, 8> estimated = horizons_from_heights(height, h);
  const std::array<cv::Mat, 8> truth = horizons_from_heights(heights_of(bump, size, h), h);
  for (std::size_t k = 0; k < 8; ++k)
    EXPECT_LT(cv::mean(cv::abs(estimated[k] - truth[k]))[0], 0.01) << "direction " << k;
}

// What the paper argues: a 2 mm step is one column of wall to the normals,
// clamped at 80 degrees, so it integrates to under a third of its height and
// casts a far shorter shadow.
TEST(IntegrateBaseline, FlattensAStepTheNormalsCannotDescribe) {
  const cv::Matx33d h = sim_homography(kGrid);
  cv::Mat normals(kGrid, CV_32FC3, cv::Scalar(0.0f, 0.0f, 1.0f));
  normals.col(100).setTo(cv::Scalar(-1.0f, 0.0f, 0.0f));  // the wall faces west
  const cv::Mat height = integrate_normals(normals, all_valid(kGrid), h);
  const float rise = height.at<float>(60, 110) - height.at<float>(60, 90);
  EXPECT_NEAR(rise, 0.1 * std::tan(80.0 * std::numbers::pi / 180.0), 0.01);
  const std::array<cv::Mat, 8> horizons = horizons_from_heights(height, h);
  const float true_e = static_cast<float>(deg(std::atan(2.0 / 1.0)));  // 1 mm west of the edge
  EXPECT_LT(horizons[2].at<float>(60, 90), true_e / 2);
}

}  // namespace
}  // namespace horizon::pipeline
