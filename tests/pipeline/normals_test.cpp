// Photometric stereo on analytic images: exact Lambertian renderings of a
// spherical bump under the eight positional lamps, so the expected normals and
// albedo are known in closed form (the simulated bench's accuracy tests are
// separate; these pin down the algebra and the shadow handling).

#include "horizon/pipeline/normals.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <random>
#include <vector>

// The normals' batch kernels are internal; their instruction sets are
// compared here directly.
#include "../../pipeline/src/normals_batch.hpp"
#include "analytic_bench.hpp"
#include "horizon/pipeline/geometry.hpp"

namespace horizon::pipeline {
namespace {

using testing::AnalyticScene;
using testing::angle_deg;
using testing::lamp_positions;
using testing::test_homography;

struct Captured {
  std::vector<CorrectedImage> corrected;
  std::vector<cv::Vec3d> lamps;
  cv::Matx33d h;
  AnalyticScene scene;
};

Captured capture(cv::Size size, double mm_per_px = 0.1) {
  Captured c{{}, lamp_positions(), test_homography(size, mm_per_px), {}};
  c.scene = testing::bump_scene(size, c.h);
  const AnalyticScene white = testing::flat_white_scene(size);
  for (const auto& lamp : c.lamps) {
    const cv::Mat target_image = testing::render(c.scene, lamp, c.h);
    const cv::Mat white_image = testing::render(white, lamp, c.h);
    c.corrected.push_back(
        correct_with_reference({target_image, white_image}, cv::Mat(), {}, lamp, c.h));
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
  for (const auto& lamp : lamp_positions()) {
    const cv::Mat white = testing::render(flat_white, lamp, h);
    corrected.push_back(correct_with_reference({white, white}, cv::Mat(), {}, lamp, h));
  }
  const NormalMaps maps = estimate_normals(corrected, lamp_positions(), h);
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

TEST(PhotometricStereo, SpecularHighlightsAreDroppedLikeShadows) {
  Captured c = capture({160, 120});
  // A glint under lamp SE on the bump (4 x the diffuse value, as a polished
  // surface shows near the mirror direction), a weaker one under W on the
  // plane in a corner, and a shadow under N overlapping the first.
  const cv::Rect glint(60, 40, 30, 30), weak_glint(0, 95, 25, 25), shadow(75, 50, 30, 30);
  c.corrected[3].value(glint) *= 4.0;
  c.corrected[6].value(weak_glint) *= 1.8;
  c.corrected[0].value(shadow) *= 0.05;
  NormalParams params;
  params.drop_highlights = true;
  const NormalMaps maps = estimate_normals(c.corrected, c.lamps, c.h, params);
  EXPECT_LT(max_angle_error(maps, c.scene), 0.05);
  EXPECT_EQ(maps.lamp_bits.at<uchar>(45, 65) & (1 << 3), 0);   // SE's glint
  EXPECT_EQ(maps.lamp_bits.at<uchar>(110, 10) & (1 << 6), 0);  // W's glint
  EXPECT_EQ(maps.lamp_bits.at<uchar>(60, 85), 0b11110110);     // N shadowed, SE glinting
  EXPECT_EQ(maps.lamp_bits.at<uchar>(100, 150), 0xff);         // untouched: every lamp
}

TEST(PhotometricStereo, ABrighterLampWithinTheLimitIsKept) {
  Captured c = capture({40, 30});
  // 30 % above Lambert's law (interreflection in a hollow, a slight sheen):
  // inside highlight_ratio, so still evidence of n . l.
  c.corrected[5].value *= 1.3;
  NormalParams params;
  params.drop_highlights = true;
  const NormalMaps maps = estimate_normals(c.corrected, c.lamps, c.h, params);
  EXPECT_EQ(cv::countNonZero(maps.lamps_used != 8), 0);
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

// The same lamps seen as one direction per image (the direction from the
// image centre): what a directional-light model would assume.
std::vector<cv::Vec3d> as_directional(const std::vector<cv::Vec3d>& lamps) {
  std::vector<cv::Vec3d> far;
  for (const auto& lamp : lamps)
    far.push_back(lamp / cv::norm(lamp) * 1e9);
  return far;
}

double error_at(const NormalMaps& maps, const AnalyticScene& scene, int row, int col) {
  return angle_deg(maps.normals.at<cv::Vec3f>(row, col), scene.normals.at<cv::Vec3f>(row, col));
}

TEST(PhotometricStereo, HighlightsAreKeptUnlessAsked) {
  Captured c = capture({40, 30});
  c.corrected[3].value *= 4.0;  // a glint everywhere under SE
  // The default: every value is Lambert's law's, so the glint stays in the
  // fit and bends the normals (the lamps opposite look dark and go instead).
  const NormalMaps kept = estimate_normals(c.corrected, c.lamps, c.h);
  int bent = 0;
  for (int row = 0; row < c.scene.albedo.rows; ++row) {
    for (int col = 0; col < c.scene.albedo.cols; ++col) {
      const bool valid = kept.valid.at<uchar>(row, col) != 0;
      bent += !valid || error_at(kept, c.scene, row, col) > 1.0 ? 1 : 0;
    }
  }
  EXPECT_GT(bent, static_cast<int>(c.scene.albedo.total() / 2));
  NormalParams params;
  params.drop_highlights = true;
  const NormalMaps dropped = estimate_normals(c.corrected, c.lamps, c.h, params);
  EXPECT_EQ(cv::countNonZero(dropped.lamp_bits & (1 << 3)), 0);
  EXPECT_LT(max_angle_error(dropped, c.scene), 0.05);
}

TEST(PhotometricStereo, PerPixelLampDirectionsBeatOneDirectionPerImage) {
  // 0.5 mm per pixel: the image spans 80 x 60 mm, so its corners see the
  // lamps (about 700 mm away) from directions several degrees apart.
  const Captured c = capture({160, 120}, 0.5);
  const NormalMaps per_pixel = estimate_normals(c.corrected, c.lamps, c.h);
  const NormalMaps directional = estimate_normals(c.corrected, as_directional(c.lamps), c.h);
  const double corner_per_pixel = error_at(per_pixel, c.scene, 0, 0);
  const double corner_directional = error_at(directional, c.scene, 0, 0);
  EXPECT_LT(corner_per_pixel, 0.05);
  EXPECT_GT(corner_directional, 1.0);  // 2.86 degrees when written
  RecordProperty("corner_error_directional_deg", std::to_string(corner_directional));
  EXPECT_LT(error_at(directional, c.scene, 60, 80), 0.05);  // the centre agrees
}

// Pixels with random normals and albedos under the eight lamps, a few
// lamps shadowed or untrusted, fitted by a kernel set from the start.
std::unique_ptr<detail::PixelBatch> fitted_batch(const detail::BatchKernels& kernels) {
  auto batch = std::make_unique<detail::PixelBatch>();
  detail::PixelBatch& b = *batch;
  b.size = detail::kBatchPixels;
  std::mt19937 random(7);
  std::uniform_real_distribution<float> uniform(-1.0f, 1.0f);
  float x_mm[detail::kBatchPixels], y_mm[detail::kBatchPixels];
  for (int i = 0; i < b.size; ++i) {
    x_mm[i] = 40.0f * uniform(random);
    y_mm[i] = 30.0f * uniform(random);
  }
  const std::vector<cv::Vec3d> lamps = lamp_positions();
  for (int k = 0; k < detail::kMaxLamps; ++k) {
    const detail::LampPosition lamp{static_cast<float>(lamps[k][0]),
                                    static_cast<float>(lamps[k][1]),
                                    static_cast<float>(lamps[k][2])};
    kernels.lamp_directions(b, k, lamp, x_mm, y_mm);
  }
  for (int i = 0; i < b.size; ++i) {
    const cv::Vec3f n = cv::normalize(cv::Vec3f(0.6f * uniform(random), 0.6f * uniform(random), 1));
    const float albedo = 0.6f + 0.3f * uniform(random);
    b.usable[i] = 0;
    for (int k = 0; k < detail::kMaxLamps; ++k) {
      const float shading = n[0] * b.lx[k][i] + n[1] * b.ly[k][i] + n[2] * b.lz[k][i];
      const float noise = 1.0f + 0.02f * uniform(random);
      const float state = uniform(random);
      const float departure = state > 0.8f ? 0.3f : state < -0.9f ? 3.0f : 1.0f;  // shadow, glint
      b.value[k][i] = albedo * std::max(shading, 0.0f) * noise * departure;
      if (uniform(random) > -0.9f)
        b.usable[i] |= 1u << k;
    }
  }
  const detail::FitLimits limits{0.1f, 0.7f, 0.05f, 1.0f / 0.7f, 0.2f};
  kernels.select_initial_lamps(b, limits);
  kernels.fit_used_lamps(b);
  kernels.find_worst_lamps(b, limits);
  kernels.finish_fits(b);
  return batch;
}

TEST(PhotometricStereo, AvxKernelsGiveTheBaselinesFloats) {
  const detail::BatchKernels* avx2 = detail::avx2_batch_kernels();
  if (avx2 == nullptr)
    GTEST_SKIP() << "no AVX2 kernels in this build or on this CPU: nothing to compare";
  const auto baseline = fitted_batch(detail::baseline_batch_kernels());
  const auto vectorised = fitted_batch(*avx2);
  int dropping = 0;
  for (int i = 0; i < baseline->size; ++i)
    dropping += baseline->ok[i] != 0 && baseline->worst[i] >= 0 ? 1 : 0;
  EXPECT_GT(dropping, 0);  // the shadow check is exercised too
  EXPECT_EQ(std::memcmp(baseline.get(), vectorised.get(), sizeof(detail::PixelBatch)), 0);
}

}  // namespace
}  // namespace horizon::pipeline
