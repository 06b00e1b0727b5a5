// Shadow detection counts the ratio threshold's histograms inside its own
// passes (speed: docs/performance.md) instead of calling histogram_threshold,
// and reuses label buffers between lamps. These check that it still chooses
// exactly what histogram_threshold chooses on the ratio image, on both of its
// paths (largest ratio at the clamp, and below it), and that repeated runs
// sharing pooled buffers give the same masks and ridges.

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "analytic_bench.hpp"
#include "horizon/pipeline/geometry.hpp"
#include "horizon/pipeline/ridges.hpp"
#include "horizon/pipeline/shadow_threshold.hpp"
#include "horizon/pipeline/shadows.hpp"

namespace horizon::pipeline {
namespace {

const cv::Size kSize(320, 240);
const cv::Matx33d kH = testing::test_homography(kSize, 0.1);
const cv::Vec3d kNorthLamp(0.0, 495.0, 495.0);

NormalMaps flat_plane() {
  NormalMaps maps;
  maps.normals = cv::Mat(kSize, CV_32FC3, cv::Scalar(0, 0, 1));
  maps.albedo = cv::Mat(kSize, CV_32FC1, cv::Scalar(0.7));
  maps.valid = cv::Mat(kSize, CV_8UC1, cv::Scalar(255));
  return maps;
}

// albedo * n . l with multiplicative noise, `shadow_level` of it in a block
// and, when `highlight`, a bright spot whose ratio is above the clamp (2).
CorrectedImage observe(const NormalMaps& maps, bool highlight) {
  CorrectedImage image{cv::Mat(kSize, CV_32FC1), cv::Mat(kSize, CV_8UC1, cv::Scalar(255))};
  cv::RNG rng(7);
  for (int row = 0; row < kSize.height; ++row) {
    for (int col = 0; col < kSize.width; ++col) {
      const cv::Point2d p = pixel_to_world(kH, col, row);
      const LampRay ray = lamp_ray(kNorthLamp, static_cast<float>(p.x), static_cast<float>(p.y));
      const float lit =
          maps.albedo.at<float>(row, col) * maps.normals.at<cv::Vec3f>(row, col).dot(ray.direction);
      const bool shadow = row >= 60 && row < 120 && col >= 40 && col < 200;
      const bool bright = highlight && row >= 200 && row < 204 && col >= 10 && col < 14;
      const double level = shadow ? 0.2 : bright ? 3.0 : 1.0;
      image.value.at<float>(row, col) =
          static_cast<float>(level * lit * (1.0 + rng.gaussian(0.03)));
    }
  }
  return image;
}

void expect_same_threshold(const ShadowThreshold& a, const ShadowThreshold& b) {
  EXPECT_EQ(a.value, b.value);
  EXPECT_EQ(a.from_histogram, b.from_histogram);
  EXPECT_EQ(a.peak_bin, b.peak_bin);
  EXPECT_EQ(a.valley_bin, b.valley_bin);
  EXPECT_EQ(a.bin_width, b.bin_width);
  EXPECT_EQ(a.smoothed, b.smoothed);
}

TEST(ShadowPasses, RatioThresholdIsHistogramThresholdOfTheRatios) {
  const NormalMaps maps = flat_plane();
  for (const bool highlight : {true, false}) {
    SCOPED_TRACE(highlight ? "largest ratio at the clamp" : "largest ratio below the clamp");
    const LampShadows s = detect_shadows(observe(maps, highlight), maps, kNorthLamp, kH);
    double largest = 0.0;
    cv::minMaxLoc(s.ratio, nullptr, &largest);
    EXPECT_EQ(largest == ShadowParams{}.ratio_range, highlight);
    // Every pixel has a normal and faces the lamp: all have a ratio.
    ASSERT_EQ(cv::countNonZero(s.attached), 0);
    const ShadowThreshold direct =
        histogram_threshold(s.ratio, s.valid, ShadowParams{}.ratio_histogram);
    EXPECT_TRUE(direct.from_histogram);
    expect_same_threshold(s.ratio_histogram, direct);
  }
}

TEST(ShadowPasses, RepeatedRunsGiveTheSameMasksAndRidges) {
  const NormalMaps maps = flat_plane();
  const CorrectedImage image = observe(maps, true);
  const LampShadows first = detect_shadows(image, maps, kNorthLamp, kH);
  const LampRidges first_ridges = find_ridges(first, kNorthLamp, kH);
  ASSERT_GT(first_ridges.accepted, 0);
  for (int run = 0; run < 3; ++run) {
    const LampShadows again = detect_shadows(image, maps, kNorthLamp, kH);
    EXPECT_EQ(cv::countNonZero(again.cast != first.cast), 0);
    EXPECT_EQ(cv::countNonZero(again.shadow != first.shadow), 0);
    const LampRidges ridges = find_ridges(again, kNorthLamp, kH);
    EXPECT_EQ(ridges.accepted, first_ridges.accepted);
    EXPECT_EQ(cv::countNonZero(ridges.ridge != first_ridges.ridge), 0);
    EXPECT_EQ(cv::norm(ridges.height_mm, first_ridges.height_mm, cv::NORM_INF), 0.0);
  }
}

TEST(ShadowPasses, AllLampsAtOnceGiveEachLampItsOwnResult) {
  // The first pass shared by the lamps must change nothing: a plane with a
  // strip facing away from some lamps (attached), pixels without a normal
  // (grey-level threshold) and pixels the image does not trust.
  NormalMaps maps = flat_plane();
  maps.normals.colRange(250, 280).setTo(cv::Scalar(-0.8, 0.0, 0.6));  // faces west
  maps.valid(cv::Rect(20, 200, 30, 20)).setTo(0);
  const std::vector<cv::Vec3d> lamps{kNorthLamp, {495.0, 0.0, 495.0}, {-350.0, -350.0, 495.0}};
  std::vector<CorrectedImage> images;
  for (size_t k = 0; k < lamps.size(); ++k) {
    images.push_back(observe(maps, k != 1));
    images.back().valid(cv::Rect(300, 10, 5, 5)).setTo(0);
  }
  const cv::Mat world = world_positions(kH, kSize);
  const std::vector<LampShadows> together = detect_shadows(images, maps, lamps, world);
  ASSERT_EQ(together.size(), lamps.size());
  for (size_t k = 0; k < lamps.size(); ++k) {
    SCOPED_TRACE(k);
    const LampShadows alone = detect_shadows(images[k], maps, lamps[k], world);
    EXPECT_EQ(together[k].ratio_threshold, alone.ratio_threshold);
    EXPECT_EQ(together[k].lit_level, alone.lit_level);
    EXPECT_EQ(together[k].ambient, alone.ambient);
    expect_same_threshold(together[k].ratio_histogram, alone.ratio_histogram);
    expect_same_threshold(together[k].grey, alone.grey);
    EXPECT_EQ(cv::norm(together[k].ratio, alone.ratio, cv::NORM_INF), 0.0);
    for (const auto mask :
         {&LampShadows::shadow, &LampShadows::attached, &LampShadows::cast, &LampShadows::valid})
      EXPECT_EQ(cv::countNonZero(together[k].*mask != alone.*mask), 0);
  }
  EXPECT_GT(cv::countNonZero(together[1].attached), 0);
}

// Cast regions of at least `min_area` pixels of `all` (every region), by
// labelling: what the small regions' filter must give.
cv::Mat regions_of_area(const cv::Mat& all, int min_area) {
  cv::Mat labels, stats, centroids;
  const int count = cv::connectedComponentsWithStats(all, labels, stats, centroids, 8, CV_32S);
  cv::Mat out = cv::Mat::zeros(all.size(), CV_8UC1);
  for (int label = 1; label < count; ++label) {
    if (stats.at<int>(label, cv::CC_STAT_AREA) >= min_area)
      out.setTo(255, labels == label);
  }
  return out;
}

TEST(ShadowPasses, SmallCastRegionsAreDroppedExactlyAsByLabelling) {
  // Specks of shadow of every small size and shape, scattered at random.
  const NormalMaps maps = flat_plane();
  CorrectedImage image = observe(maps, false);
  cv::RNG rng(3);
  for (int row = 0; row < kSize.height; ++row) {
    for (int col = 0; col < kSize.width; ++col) {
      if (rng.uniform(0.0, 1.0) < 0.15)
        image.value.at<float>(row, col) *= 0.1F;
    }
  }
  ShadowParams every_region;
  every_region.min_cast_area_px = 1;
  const LampShadows all = detect_shadows(image, maps, kNorthLamp, kH, every_region);
  for (const int min_area : {2, 3, 5, 9, 10, 40}) {
    SCOPED_TRACE(min_area);
    ShadowParams params;
    params.min_cast_area_px = min_area;
    const LampShadows s = detect_shadows(image, maps, kNorthLamp, kH, params);
    const cv::Mat expected = regions_of_area(all.cast, min_area);
    EXPECT_GT(cv::countNonZero(all.cast != expected), 0);  // some regions are dropped
    EXPECT_EQ(cv::countNonZero(s.cast != expected), 0);
  }
}

}  // namespace
}  // namespace horizon::pipeline
