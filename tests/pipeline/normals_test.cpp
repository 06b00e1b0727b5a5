// Photometric stereo on analytic images: exact Lambertian renderings of a
// spherical bump under the eight positional lamps, so the expected normals and
// albedo are known in closed form (the simulated bench's accuracy tests are
// separate; these pin down the algebra and the shadow handling).

#include "horizon/pipeline/normals.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "horizon/pipeline/geometry.hpp"

namespace horizon::pipeline {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::vector<cv::Vec3d> standard_lamps() {
  std::vector<cv::Vec3d> lamps;
  for (int k = 0; k < 8; ++k) {
    const double azimuth = k * kPi / 4.0;  // compass: N = +y, E = +x
    lamps.emplace_back(495.0 * std::sin(azimuth), 495.0 * std::cos(azimuth), 495.0);
  }
  return lamps;
}

// 0.1 mm per pixel, origin at the image centre, y up.
cv::Matx33d test_homography(cv::Size size) {
  return {0.1, 0.0, -0.05 * (size.width - 1), 0.0, -0.1, 0.05 * (size.height - 1), 0.0, 0.0, 1.0};
}

struct Scene {
  cv::Mat normals;  // CV_32FC3
  cv::Mat albedo;   // CV_32FC1
};

// A spherical cap of radius 6 mm rising 3 mm at the centre, on a plane whose
// albedo alternates between 0.3 and 0.8 in 2 mm squares.
Scene bump_scene(cv::Size size, const cv::Matx33d& h) {
  Scene scene{cv::Mat(size, CV_32FC3), cv::Mat(size, CV_32FC1)};
  const double radius = 6.0, centre_below = 3.0;
  for (int row = 0; row < size.height; ++row) {
    for (int col = 0; col < size.width; ++col) {
      const cv::Point2d p = pixel_to_world(h, col, row);
      const double r2 = p.x * p.x + p.y * p.y;
      cv::Vec3f n(0, 0, 1);
      if (r2 < radius * radius - centre_below * centre_below) {
        const double z = std::sqrt(radius * radius - r2);
        n = cv::Vec3f(static_cast<float>(p.x / radius), static_cast<float>(p.y / radius),
                      static_cast<float>(z / radius));
      }
      scene.normals.at<cv::Vec3f>(row, col) = n;
      const bool dark =
          (static_cast<int>(std::floor(p.x / 2.0)) + static_cast<int>(std::floor(p.y / 2.0))) % 2 ==
          0;
      scene.albedo.at<float>(row, col) = dark ? 0.3f : 0.8f;
    }
  }
  return scene;
}

LinearImage render(const Scene& scene, const cv::Vec3d& lamp, const cv::Matx33d& h, bool white) {
  const cv::Size size = scene.albedo.size();
  LinearImage image{cv::Mat(size, CV_32FC1), cv::Mat::zeros(size, CV_8UC1)};
  for (int row = 0; row < size.height; ++row) {
    for (int col = 0; col < size.width; ++col) {
      const cv::Point2d p = pixel_to_world(h, col, row);
      const LampRay ray = lamp_ray(lamp, static_cast<float>(p.x), static_cast<float>(p.y));
      const float falloff = 2.0e5f / (ray.distance_mm * ray.distance_mm);
      const cv::Vec3f n = white ? cv::Vec3f(0, 0, 1) : scene.normals.at<cv::Vec3f>(row, col);
      const float rho = white ? 1.0f : scene.albedo.at<float>(row, col);
      image.value.at<float>(row, col) = rho * std::max(0.0f, n.dot(ray.direction)) * falloff;
    }
  }
  return image;
}

struct Captured {
  std::vector<CorrectedImage> corrected;
  std::vector<cv::Vec3d> lamps;
  cv::Matx33d h;
  Scene scene;
};

Captured capture(cv::Size size) {
  Captured c{{}, standard_lamps(), test_homography(size), {}};
  c.scene = bump_scene(size, c.h);
  for (const auto& lamp : c.lamps) {
    c.corrected.push_back(correct_with_reference(
        render(c.scene, lamp, c.h, false), render(c.scene, lamp, c.h, true), cv::Mat(), lamp, c.h));
  }
  return c;
}

double angle_deg(const cv::Vec3f& a, const cv::Vec3f& b) {
  const double cosine = std::clamp(static_cast<double>(a.dot(b)), -1.0, 1.0);
  return std::acos(cosine) * 180.0 / kPi;
}

double max_angle_error(const NormalMaps& maps, const Scene& scene) {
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
  Scene flat_white{cv::Mat(size, CV_32FC3, cv::Scalar(0, 0, 1)), cv::Mat(size, CV_32FC1, 1.0)};
  std::vector<CorrectedImage> corrected;
  for (const auto& lamp : standard_lamps()) {
    const LinearImage white = render(flat_white, lamp, h, true);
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
