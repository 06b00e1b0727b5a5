#include "horizon/pipeline/geometry.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "analytic_bench.hpp"

namespace horizon::pipeline {
namespace {

// A mild perspective: 0.08 mm per pixel, the board a little off-centre and
// rotated by 4 degrees, the camera tilted slightly.
cv::Matx33d true_homography() {
  const double c = std::cos(0.07), s = std::sin(0.07);
  const cv::Matx33d pixel_to_centred(1, 0, -320, 0, -1, 240, 0, 0, 1);
  const cv::Matx33d rotate_scale(0.08 * c, -0.08 * s, 1.5, 0.08 * s, 0.08 * c, -0.7, 1e-5, 2e-5, 1);
  return rotate_scale * pixel_to_centred;
}

cv::Mat render_board(const cv::Matx33d& px_to_mm, const CheckerboardSpec& board, bool flipped) {
  return testing::render_checkerboard(px_to_mm, {640, 480}, board.inner_cols, board.inner_rows,
                                      board.square_mm, flipped);
}

double max_world_error_mm(const cv::Matx33d& fitted, const cv::Matx33d& truth) {
  double worst = 0.0;
  for (int row = 0; row < 480; row += 40) {
    for (int col = 0; col < 640; col += 40) {
      const cv::Point2d a = pixel_to_world(fitted, col, row);
      const cv::Point2d b = pixel_to_world(truth, col, row);
      worst = std::max(worst, std::hypot(a.x - b.x, a.y - b.y));
    }
  }
  return worst;
}

TEST(Checkerboard, FitsTheHomographyInTheWorldFrame) {
  const CheckerboardSpec board{9, 6, 5.0};
  const PlaneGeometry geometry =
      fit_checkerboard(render_board(true_homography(), board, false), board);
  EXPECT_EQ(geometry.corners, 54);
  EXPECT_LT(geometry.rms_mm, 0.02);
  EXPECT_LT(max_world_error_mm(geometry.px_to_mm, true_homography()), 0.1);
  // x to the image right, y to the image top.
  const cv::Point2d centre = pixel_to_world(geometry.px_to_mm, 320, 240);
  const cv::Point2d right = pixel_to_world(geometry.px_to_mm, 420, 240);
  const cv::Point2d up = pixel_to_world(geometry.px_to_mm, 320, 140);
  EXPECT_GT(right.x - centre.x, 7.0);
  EXPECT_GT(up.y - centre.y, 7.0);
}

TEST(Checkerboard, TurnedBoardGivesTheSameFrame) {
  const CheckerboardSpec board{9, 6, 5.0};
  const PlaneGeometry geometry =
      fit_checkerboard(render_board(true_homography(), board, true), board);
  EXPECT_LT(max_world_error_mm(geometry.px_to_mm, true_homography()), 0.1);
}

TEST(Checkerboard, SixteenBitImagesWork) {
  const CheckerboardSpec board{9, 6, 5.0};
  cv::Mat image16;
  render_board(true_homography(), board, false).convertTo(image16, CV_16U, 64.0);
  const PlaneGeometry geometry = fit_checkerboard(image16, board);
  EXPECT_LT(max_world_error_mm(geometry.px_to_mm, true_homography()), 0.1);
}

TEST(Checkerboard, LargeImagesAreDetectedReducedAndRefinedAtFullSize) {
  // 2400x1800 is detected on a reduced copy; the fit must still be sub-pixel.
  const cv::Size size(2400, 1800);
  const cv::Matx33d truth = testing::test_homography(size, 0.04);
  const CheckerboardSpec board{9, 6, 5.0};
  const PlaneGeometry geometry =
      fit_checkerboard(testing::render_checkerboard(truth, size, 9, 6, 5.0), board);
  EXPECT_LT(geometry.rms_mm, 0.01);
  const cv::Point2d a = pixel_to_world(geometry.px_to_mm, 1200, 900);
  const cv::Point2d b = pixel_to_world(truth, 1200, 900);
  EXPECT_LT(std::hypot(a.x - b.x, a.y - b.y), 0.02);  // half a pixel is 0.02 mm
}

TEST(Checkerboard, WrongCornerCountIsAClearError) {
  const CheckerboardSpec printed{9, 6, 5.0};
  const CheckerboardSpec claimed{7, 7, 5.0};
  try {
    fit_checkerboard(render_board(true_homography(), printed, false), claimed);
    FAIL() << "expected GeometryError";
  } catch (const GeometryError& error) {
    EXPECT_NE(std::string(error.what()).find("7x7 inner corners not found"), std::string::npos)
        << error.what();
  }
}

TEST(Checkerboard, TooFewCornersIsAClearError) {
  EXPECT_THROW(fit_checkerboard(cv::Mat(48, 64, CV_8UC1, cv::Scalar(128)), {2, 2, 5.0}),
               GeometryError);
}

TEST(Checkerboard, BlankImageIsAClearError) {
  EXPECT_THROW(fit_checkerboard(cv::Mat(480, 640, CV_8UC1, cv::Scalar(128)), {9, 6, 5.0}),
               GeometryError);
}

TEST(Checkerboard, ResidualAboveTheLimitIsRefused) {
  const CheckerboardSpec board{9, 6, 5.0};
  const cv::Mat image = render_board(true_homography(), board, false);
  try {
    fit_checkerboard(image, board, GeometryParams{1e-6});
    FAIL() << "expected GeometryError";
  } catch (const GeometryError& error) {
    EXPECT_NE(std::string(error.what()).find("is above the limit"), std::string::npos);
  }
}

TEST(ExplicitHomography, SingularOrNonFiniteIsRefused) {
  EXPECT_THROW(explicit_geometry(cv::Matx33d::zeros()), GeometryError);
  EXPECT_THROW(explicit_geometry(cv::Matx33d(1, 0, 0, 0, NAN, 0, 0, 0, 1)), GeometryError);
  EXPECT_NO_THROW(explicit_geometry(true_homography()));
}

TEST(WorldPositions, MatchPixelToWorld) {
  const cv::Mat world = world_positions(true_homography(), {64, 48});
  for (int row = 0; row < 48; row += 7) {
    for (int col = 0; col < 64; col += 9) {
      const cv::Point2d p = pixel_to_world(true_homography(), col, row);
      EXPECT_NEAR(world.at<cv::Vec2f>(row, col)[0], p.x, 1e-4);
      EXPECT_NEAR(world.at<cv::Vec2f>(row, col)[1], p.y, 1e-4);
    }
  }
}

TEST(LampRay, PointsFromTheSurfaceToTheLamp) {
  const LampRay ray = lamp_ray({0.0, 495.0, 495.0}, 0.0f, 0.0f);
  EXPECT_NEAR(ray.distance_mm, 495.0 * std::sqrt(2.0), 1e-3);
  EXPECT_NEAR(ray.direction[1], std::sqrt(0.5), 1e-6);
  EXPECT_NEAR(ray.direction[2], std::sqrt(0.5), 1e-6);
  // A pixel 100 mm east sees the north lamp from a different direction.
  const LampRay corner = lamp_ray({0.0, 495.0, 495.0}, 100.0f, 0.0f);
  EXPECT_LT(corner.direction[0], -0.13);
}

}  // namespace
}  // namespace horizon::pipeline
