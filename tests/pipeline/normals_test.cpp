// Photometric stereo on analytic images: exact Lambertian renderings of a
// spherical bump under the eight positional lamps, so the expected normals and
// albedo are known in closed form (the simulated bench's accuracy tests are
// separate; these pin down the algebra and the shadow handling).

#include "horizon/pipeline/normals.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "analytic_bench.hpp"
#include "horizon/pipeline/geometry.hpp"

namespace horizon::pipeline {
namespace {

using testing::AnalyticScene;
using testing::angle_deg;
using testing::standard_lamps;
using testing::test_homography;

struct Captured {
  std::vector<CorrectedImage> corrected;
  std::vector<cv::Vec3d> lamps;
  cv::Matx33d h;
  AnalyticScene scene;
};

Captured capture(cv::Size size) {
  Captured c{{}, standard_lamps(), test_homography(size), {}};
  c.scene = testing::bump_scene(size, c.h);
  const AnalyticScene white = testing::flat_white_scene(size);
  for (const auto& lamp : c.lamps) {
    c.corrected.push_back(correct_with_reference(testing::render(c.scene, lamp, c.h),
                                                 testing::render(white, lamp, c.h), cv::Mat(), lamp,
                                                 c.h));
  }
  return c;
}

double max_angle_error(const NormalMaps& maps, const AnalyticScene& scene) {
  double worst = 0.0;
  for (int row = 0; row < scene.albedo.rows; ++row) {
    for (int col = 0; col < scene.albedo.cols; ++col) {
      EXPECT_EQ(maps.valid.at<uchar>(row, col), 255) << "no normal at " << col << "," << row;
      worst = std::max(worst, angle_deg(maps.normals.at<cv::Vec3f>(row, col),
                                        scene.normals.at<cv::Vec3f>(row, col)));
    }
  }
  return worst;
}

TEST(PhotometricStereo, WhiteReferenceAsTargetGivesZEverywhere) {
  const cv::Size size(160, 120);
  const cv::Matx33d h = test_homography(size);
  const AnalyticScene flat_white = testing::flat_white_scene(size);
  std::vector<CorrectedImage> corrected;
  for (const auto& lamp : standard_lamps()) {
    const LinearImage white = testing::render(flat_white, lamp, h);
    corrected.push_back(correct_with_reference(white, white, cv::Mat(), lamp, h));
  }
  const NormalMaps maps = estimate_normals(corrected, standard_lamps(), h);
  EXPECT_LT(max_angle_error(maps, flat_white), 0.01);
  double min_albedo = 0.0, max_albedo = 0.0;
  cv::minMaxLoc(maps.albedo, &min_albedo, &max_albedo);
  EXPECT_NEAR(min_albedo, 1.0, 1e-4);
  EXPECT_NEAR(max_albedo, 1.0, 1e-4);
}

TEST(PhotometricStereo, RecoversNormalsAndAlbedoOfABumpExactly) {
  const Captured c = capture({160, 120});
  const NormalMaps maps = estimate_normals(c.corrected, c.lamps, c.h);
  EXPECT_LT(max_angle_error(maps, c.scene), 0.05);
  cv::Mat relative_error;
  cv::absdiff(maps.albedo, c.scene.albedo, relative_error);
  cv::divide(relative_error, c.scene.albedo, relative_error);
  double worst = 0.0;
  cv::minMaxLoc(relative_error, nullptr, &worst);
  EXPECT_LT(worst, 1e-3);
}

TEST(PhotometricStereo, CastShadowsInTwoImagesDoNotBendTheNormals) {
  Captured c = capture({160, 120});
  // Lamps N and E shadowed over a block of the bump's flank and the plane:
  // what is left there is stray light, 3% of the lit value.
  const cv::Rect shadow(60, 40, 40, 30);
  c.corrected[0].value(shadow) *= 0.03;
  c.corrected[2].value(shadow) *= 0.03;
  const NormalMaps maps = estimate_normals(c.corrected, c.lamps, c.h);
  EXPECT_LT(max_angle_error(maps, c.scene), 0.05);
  for (int row = shadow.y; row < shadow.y + shadow.height; ++row) {
    for (int col = shadow.x; col < shadow.x + shadow.width; ++col) {
      const uchar bits = maps.lamp_bits.at<uchar>(row, col);
      ASSERT_EQ(bits & 0b101, 0) << "a shadowed lamp was used at " << col << "," << row;
    }
  }
}

TEST(PhotometricStereo, PartialShadowAtHalfBrightnessIsDroppedToo) {
  Captured c = capture({160, 120});
  const cv::Rect shadow(10, 10, 30, 30);  // on the flat plane
  c.corrected[4].value(shadow) *= 0.5;
  const NormalMaps maps = estimate_normals(c.corrected, c.lamps, c.h);
  EXPECT_LT(max_angle_error(maps, c.scene), 0.05);
  EXPECT_EQ(maps.lamps_used.at<uchar>(20, 20), 7);
}

TEST(PhotometricStereo, FewerThanThreeLampsLeavesNoNormal) {
  Captured c = capture({40, 30});
  for (int k = 0; k < 6; ++k)
    c.corrected[k].valid.setTo(0);
  const NormalMaps maps = estimate_normals(c.corrected, c.lamps, c.h);
  EXPECT_EQ(cv::countNonZero(maps.valid), 0);
  EXPECT_EQ(cv::countNonZero(maps.lamps_used), 0);
}

TEST(PhotometricStereo, ClippedPixelsAreNotUsed) {
  Captured c = capture({40, 30});
  c.corrected[1].valid.at<uchar>(15, 20) = 0;
  c.corrected[1].value.at<float>(15, 20) = 100.0f;  // a clipped value says nothing
  const NormalMaps maps = estimate_normals(c.corrected, c.lamps, c.h);
  EXPECT_EQ(maps.lamp_bits.at<uchar>(15, 20) & 0b10, 0);
  EXPECT_LT(angle_deg(maps.normals.at<cv::Vec3f>(15, 20), c.scene.normals.at<cv::Vec3f>(15, 20)),
            0.05);
}

}  // namespace
}  // namespace horizon::pipeline
