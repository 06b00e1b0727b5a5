// Ground truth: exact horizons from the height field, normals, and the
// pixel -> world homography checked against OpenCV's checkerboard detector.

#include "horizon/sim/ground_truth.hpp"

#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "sim_test_support.hpp"

namespace horizon::sim {
namespace {

using testing::ground_of;
using testing::small_setup;

constexpr double kDeg = 180.0 / std::numbers::pi;

// A long north-south wall of height h: from a ground point at distance d to its
// west face, the horizon toward the East is atan(h / d). The grid puts a face up
// to one cell from where it truly is, so this test uses cells of 0.17 mm as at
// 1600 x 1200 (0.14 mm), on a narrower view to keep the grid small.
TEST(GroundTruth, HorizonOfLongWallIsAtanHeightOverDistance) {
  RenderSetup setup = small_setup();
  setup.camera.fov_deg = 20.0;
  setup.optics.cells_per_pixel = 4.0;
  const double h = 20.0;
  const double face_x = 40.0;
  const Renderer renderer(
      testing::scene_with({Box{{{face_x + 5.0, 0.0}, 0.0}, {10.0, 300.0}, h}, Combine::Max, {}}),
      setup);
  const GroundTruth truth = ground_truth(renderer);
  const cv::Mat& east = truth.horizons[2].elevation_deg;
  const cv::Mat& west = truth.horizons[6].elevation_deg;
  ASSERT_EQ(truth.horizons[2].name, "E");
  const int row = 120;
  int checked = 0;
  for (int col = 0; col < 320; ++col) {
    const double d = face_x - ground_of(setup.camera, col, row).x;
    if (d >= 8.0 && d <= 150.0) {
      EXPECT_NEAR(east.at<float>(row, col), std::atan(h / d) * kDeg, 0.5) << "d = " << d;
      EXPECT_EQ(west.at<float>(row, col), 0.0F) << "nothing to the west";
      ++checked;
    }
  }
  EXPECT_GT(checked, 80);
  const double direct = horizon_elevation_deg(renderer.height_field(), {face_x - 30.0, 0.0}, 90.0);
  EXPECT_NEAR(direct, std::atan(h / 30.0) * kDeg, 0.5);
}

// The horizon clamps at 0 in a direction that only goes down, and reaches the
// slope of the surface itself on the flank of a bump (attached shadow).
TEST(GroundTruth, HorizonOfBumpFlank) {
  const RenderSetup setup = small_setup();
  const Renderer renderer(
      testing::scene_with({Bump{{{0.0, 0.0}, 0.0}, 10.0, 15.0}, Combine::Add, {}}), setup);
  const HeightField& field = renderer.height_field();
  // On the west flank at x = -15 mm (one sigma), the surface rises toward the East.
  const double slope = 10.0 / 15.0 * std::exp(-0.5);  // dh/dx at one sigma
  EXPECT_GE(horizon_elevation_deg(field, {-15.0, 0.0}, 90.0), std::atan(slope) * kDeg - 0.5);
  EXPECT_EQ(horizon_elevation_deg(field, {-15.0, 0.0}, 270.0), 0.0);
  // The summit sees the whole sky.
  EXPECT_LT(horizon_elevation_deg(field, {0.0, 0.0}, 0.0), 0.5);
}

// The swept horizon maps agree with a direct march from the same point, on
// continuously bumpy relief.
TEST(GroundTruth, SweptHorizonsAgreeWithMarching) {
  const RenderSetup setup = small_setup();
  const Renderer renderer(preset_scene("plaster"), setup);
  const GroundTruth truth = ground_truth(renderer);
  cv::RNG rng(3);
  std::vector<double> errors;
  for (int i = 0; i < 400; ++i) {
    const int row = rng.uniform(20, 220);
    const int col = rng.uniform(20, 300);
    const int k = rng.uniform(0, 8);
    const cv::Vec3f p = renderer.surface().point_mm.at<cv::Vec3f>(row, col);
    const double marched = horizon_elevation_deg(renderer.height_field(), {p[0], p[1]}, 45.0 * k);
    errors.push_back(std::abs(
        marched - truth.horizons[static_cast<std::size_t>(k)].elevation_deg.at<float>(row, col)));
  }
  std::sort(errors.begin(), errors.end());
  // Measured 0.3 and 1.8 degrees: the maps interpolate between cells of 0.68 mm,
  // and this relief has 4 mm features.
  EXPECT_LT(errors[errors.size() / 2], 0.4);
  EXPECT_LT(errors[errors.size() * 95 / 100], 2.5);
}

// A far light (directional) at a standard azimuth shadows a pixel exactly when
// its elevation is below the horizon there (attached shadows included): the
// maps and the renderer agree.
void expect_horizon_predicts_shadows(const std::string& scene, double elevation, int min_shadow) {
  const RenderSetup setup = small_setup();
  const Renderer renderer(preset_scene(scene), setup);
  const GroundTruth truth = ground_truth(renderer);
  for (const int k : {0, 3, 6}) {
    const LampShading shading = renderer.shade(testing::lamp_at(45.0 * k, elevation, 1e6));
    const cv::Mat shadowed = shading.cast | shading.attached;
    const cv::Mat predicted = truth.horizons[static_cast<std::size_t>(k)].elevation_deg > elevation;
    const int disagree = cv::countNonZero(shadowed != predicted);
    const int shadow = cv::countNonZero(shadowed);
    EXPECT_GT(shadow, min_shadow) << scene;
    // Measured 4-6 %: pixels within a cell of a wall, where the horizon changes
    // by degrees across one cell and is interpolated.
    EXPECT_LT(disagree, shadow * 8 / 100) << scene << ", azimuth " << 45 * k;
  }
}

TEST(GroundTruth, HorizonPredictsTheRenderedShadows) {
  expect_horizon_predicts_shadows("small-objects", 30.0, 300);
  expect_horizon_predicts_shadows("plaster", 20.0, 300);  // no shadow acne on the relief
}

TEST(GroundTruth, NormalsOfHemisphereMatchTheSphere) {
  const RenderSetup setup = small_setup();
  const double radius = 25.0;
  const Renderer renderer(
      testing::scene_with({Hemisphere{{{0.0, 0.0}, 0.0}, radius}, Combine::Max, {}}), setup);
  const GroundTruth truth = ground_truth(renderer);
  std::vector<double> errors;
  for (int row = 0; row < 240; ++row) {
    for (int col = 0; col < 320; ++col) {
      const cv::Vec3d p(renderer.surface().point_mm.at<cv::Vec3f>(row, col));
      if (p[2] > 0.3 * radius) {  // away from the steep rim
        const cv::Vec3d n(truth.normals.at<cv::Vec3f>(row, col));
        errors.push_back(std::acos(std::min(1.0, n.dot(cv::normalize(p)))) * kDeg);
      }
    }
  }
  ASSERT_GT(errors.size(), 500U);
  std::sort(errors.begin(), errors.end());
  EXPECT_LT(errors[errors.size() / 2], 0.5);
  EXPECT_LT(errors[errors.size() * 95 / 100], 2.0);
}

// OpenCV finds the board at its configured size, and the corners it finds sit
// where the exact homography puts the board's corners.
TEST(GroundTruth, CheckerboardIsFoundWhereTheHomographySaysItIs) {
  const RenderSetup setup = small_setup();
  const CheckerboardTarget board;  // 9 x 6 inner corners, 30 mm squares
  const Renderer renderer(checkerboard_scene(board), setup);
  const ExposedFrame frame =
      expose(renderer.radiance(0), Exposure{}, sensor_preset(NoisePreset::Realistic), 3, 0);
  cv::Mat gray;
  frame.image.convertTo(gray, CV_8U, 255.0 / 65535.0);
  const cv::Size pattern(board.inner_cols, board.inner_rows);
  std::vector<cv::Point2f> corners;
  ASSERT_TRUE(cv::findChessboardCorners(gray, pattern, corners));
  cv::cornerSubPix(gray, corners, cv::Size(5, 5), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 40, 0.01));
  const cv::Matx33d to_mm = ground_truth(renderer).homography_px_to_mm;
  double worst = 0.0;
  for (const cv::Point2f& c : corners) {
    const cv::Vec3d w = to_mm * cv::Vec3d(c.x, c.y, 1.0);
    const double x = w[0] / w[2] / board.square_mm + 0.5 * (board.inner_cols - 1);
    const double y = w[1] / w[2] / board.square_mm + 0.5 * (board.inner_rows - 1);
    // Every corner found lies on the board's grid of inner corners.
    worst = std::max({worst, std::abs(x - std::round(x)), std::abs(y - std::round(y))});
  }
  EXPECT_LT(worst * board.square_mm, 0.5) << "mm off the grid";
  EXPECT_EQ(static_cast<int>(corners.size()), board.inner_cols * board.inner_rows);
}

TEST(GroundTruth, HomographyInvertsTheProjection) {
  const PinholeCamera camera = small_setup().camera;
  const cv::Matx33d h = camera.homography_px_to_mm();
  for (const cv::Point3d& world :
       {cv::Point3d(0, 0, 0), cv::Point3d(-150, 100, 0), cv::Point3d(80, -60, 0)}) {
    const cv::Point2d px = camera.project(world);
    const cv::Vec3d back = h * cv::Vec3d(px.x, px.y, 1.0);
    EXPECT_NEAR(back[0] / back[2], world.x, 1e-9);
    EXPECT_NEAR(back[1] / back[2], world.y, 1e-9);
  }
  EXPECT_NEAR(camera.project({0, 0, 0}).x, 159.5, 1e-12);  // the image centre
  EXPECT_LT(camera.project({0, 100, 0}).y, 119.5);         // North is up
}

TEST(GroundTruth, CastAndAttachedMasksPerLamp) {
  RenderSetup setup = small_setup();
  const Renderer renderer(preset_scene("tall-boxes"), setup);
  const GroundTruth truth = ground_truth(renderer);
  ASSERT_EQ(truth.lamps.size(), 8U);
  for (const LampTruth& lamp : truth.lamps) {
    const int cast = cv::countNonZero(lamp.cast);
    const int both = cv::countNonZero(lamp.cast & lamp.attached);
    EXPECT_GT(cast, 300) << lamp.name;  // 25 mm boxes cast ~18 px shadows
    EXPECT_EQ(both, 0) << lamp.name;
  }
}

}  // namespace
}  // namespace horizon::sim
