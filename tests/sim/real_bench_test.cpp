// What real benches show (issue 15): reflector beams, a tilted camera, JPEG
// frames and rough ground casting its own small shadows.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "horizon/sim/renderer.hpp"
#include "horizon/sim/sensor.hpp"
#include "sim_test_support.hpp"

namespace horizon::sim {
namespace {

using testing::flat_scene;
using testing::lamp_at;
using testing::small_setup;

double degrees_between(const cv::Vec3d& a, const cv::Vec3d& b) {
  return std::acos(std::clamp(a.dot(b) / std::sqrt(a.dot(a) * b.dot(b)), -1.0, 1.0)) * 180.0 /
         std::numbers::pi;
}

TEST(Beam, FactorIsOneInsideHalfAtTheBeamAngleAndZeroBeyondTheEdge) {
  const Beam beam{30.0, 10.0, {0, 0, 0}};
  const cv::Vec3d lamp(0, 0, 500);
  const auto at_angle = [&](double deg) {
    const double r = 500.0 * std::tan(deg * std::numbers::pi / 180.0);
    return beam_factor(beam, lamp, {r, 0, 0});
  };
  EXPECT_DOUBLE_EQ(at_angle(0.0), 1.0);
  EXPECT_DOUBLE_EQ(at_angle(9.9), 1.0);    // inside (30 - 10) / 2
  EXPECT_NEAR(at_angle(15.0), 0.5, 1e-9);  // the beam angle is the full width at half maximum
  EXPECT_NEAR(at_angle(12.5), 0.5 * (1.0 + std::cos(std::numbers::pi * 0.25)), 1e-9);
  EXPECT_DOUBLE_EQ(at_angle(20.1), 0.0);  // beyond (30 + 10) / 2
}

// The white reference under a beam is the bare bulb's image times the beam's
// profile: the cone's soft edge crosses the view.
TEST(Beam, WhiteReferenceShowsTheConeEdge) {
  const RenderSetup setup = small_setup();
  const Renderer renderer(flat_scene(), setup);
  SimLamp bare = lamp_at(180.0, 60.0, 500.0);
  SimLamp cone = bare;
  cone.beam = Beam{24.0, 8.0, {0, 0, 0}};
  const cv::Mat with_beam = renderer.render(cone);
  const cv::Mat without = renderer.render(bare);
  const cv::Mat& points = renderer.surface().point_mm;
  int inside = 0;
  int half = 0;
  int dark = 0;
  for (int row = 0; row < points.rows; row += 3) {
    for (int col = 0; col < points.cols; col += 3) {
      const cv::Vec3d p(points.at<cv::Vec3f>(row, col));
      const double off = degrees_between(-cone.position_mm, p - cone.position_mm);
      const double ratio = with_beam.at<float>(row, col) / without.at<float>(row, col);
      // Tolerance 1e-5: float radiance, and the visible point stored as float.
      EXPECT_NEAR(ratio, beam_factor(*cone.beam, cone.position_mm, p), 1e-5);
      inside += off < 7.9 ? 1 : 0;
      dark += off > 16.1 ? 1 : 0;
      if (std::abs(off - 12.0) < 0.05) {
        ++half;
        EXPECT_NEAR(ratio, 0.5, 0.01) << "at " << off << " degrees";
      }
    }
  }
  EXPECT_GT(inside, 100);  // the view holds the flat top, the edge and the dark outside
  EXPECT_GT(half, 3);
  EXPECT_GT(dark, 100);
}

TEST(TiltedCamera, HomographyIsExactAndTheRaysAgree) {
  PinholeCamera camera = with_size(PinholeCamera{}, 320, 240);
  camera.tilt_deg = {0.6, -0.4};
  const cv::Matx33d h = camera.homography_px_to_mm();
  for (const cv::Point3d world : {cv::Point3d(0, 0, 0), cv::Point3d(120, -80, 0),
                                  cv::Point3d(-170, 110, 0), cv::Point3d(33.3, 44.4, 0)}) {
    const cv::Point2d pixel = camera.project(world);
    const cv::Vec3d back = h * cv::Vec3d(pixel.x, pixel.y, 1.0);
    EXPECT_NEAR(back[0] / back[2], world.x, 1e-9);
    EXPECT_NEAR(back[1] / back[2], world.y, 1e-9);
  }
  // A 0.6-degree tilt about x moves the view's centre north by 600 tan(0.6 deg).
  const cv::Point2d centre = camera.principal_point();
  const cv::Vec3d middle = h * cv::Vec3d(centre.x, centre.y, 1.0);
  EXPECT_NEAR(middle[1] / middle[2], 600.0 * std::tan(0.6 * std::numbers::pi / 180.0), 0.05);
  // and the negative y tilt turns it east by 600 tan(0.4 deg).
  EXPECT_NEAR(middle[0] / middle[2], 600.0 * std::tan(0.4 * std::numbers::pi / 180.0), 0.05);
  // The rendered view agrees: each pixel's visible point on the flat target is
  // the homography's (float storage: 1e-3 mm).
  RenderSetup setup = small_setup();
  setup.camera = camera;
  const Renderer renderer(flat_scene(), setup);
  for (const cv::Point pixel : {cv::Point(0, 0), cv::Point(319, 239), cv::Point(200, 30)}) {
    const cv::Vec3f seen = renderer.surface().point_mm.at<cv::Vec3f>(pixel);
    const cv::Vec3d mapped = h * cv::Vec3d(pixel.x, pixel.y, 1.0);
    EXPECT_NEAR(seen[0], mapped[0] / mapped[2], 2e-3);
    EXPECT_NEAR(seen[1], mapped[1] / mapped[2], 2e-3);
  }
}

TEST(TiltedCamera, LevelCameraIsUnchanged) {
  const PinholeCamera level = with_size(PinholeCamera{}, 320, 240);
  const double s = level.pixel_mm(0.0);
  const cv::Matx33d h = level.homography_px_to_mm();
  EXPECT_DOUBLE_EQ(h(0, 0), s);
  EXPECT_DOUBLE_EQ(h(1, 1), -s);
  EXPECT_EQ(level.ray(10, 20),
            cv::Vec3d((10 - 159.5) / level.focal_px(), -(20 - 119.5) / level.focal_px(), -1.0));
}

SensorParams jpeg_sensor(int quality) {
  SensorParams sensor = sensor_preset(NoisePreset::None);
  sensor.bit_depth = 8;
  sensor.response = ResponseCurve::Srgb;
  sensor.jpeg_quality = quality;
  return sensor;
}

// A smooth ramp with a sharp bright square: what block compression smears.
cv::Mat test_radiance() {
  cv::Mat radiance(240, 320, CV_32FC1);
  for (int row = 0; row < radiance.rows; ++row) {
    for (int col = 0; col < radiance.cols; ++col) {
      radiance.at<float>(row, col) = 0.2F + 0.0035F * static_cast<float>(col);
    }
  }
  radiance(cv::Rect(101, 61, 50, 40)).setTo(1.6);
  return radiance;
}

TEST(Jpeg, FramesAreEightBitCodesWithBoundedBlockArtefacts) {
  const cv::Mat radiance = test_radiance();
  const ExposedFrame raw = expose(radiance, Exposure{}, jpeg_sensor(0), 1, 0);
  const ExposedFrame jpeg = expose(radiance, Exposure{}, jpeg_sensor(90), 1, 0);
  const ExposedFrame rough = expose(radiance, Exposure{}, jpeg_sensor(30), 1, 0);
  cv::Mat remainder;
  cv::Mat codes;
  jpeg.image.convertTo(codes, CV_32S);
  cv::Mat modulo = codes - (codes / 257) * 257;
  EXPECT_EQ(cv::countNonZero(modulo), 0);  // 8-bit codes, stored x 257
  cv::Mat raw8;
  cv::Mat jpeg8;
  cv::Mat rough8;
  raw.image.convertTo(raw8, CV_32F, 1.0 / 257.0);
  jpeg.image.convertTo(jpeg8, CV_32F, 1.0 / 257.0);
  rough.image.convertTo(rough8, CV_32F, 1.0 / 257.0);
  const cv::Mat error = cv::abs(jpeg8 - raw8);
  const cv::Mat rough_error = cv::abs(rough8 - raw8);
  // Quality 90: on the smooth ramp within 2 codes, at the square's edges
  // ringing of at most 12 codes; quality 30 is visibly worse.
  EXPECT_LE(cv::norm(error(cv::Rect(176, 120, 128, 112)), cv::NORM_INF), 2.0);
  EXPECT_LE(cv::norm(error, cv::NORM_INF), 12.0);
  EXPECT_GT(cv::norm(error, cv::NORM_INF), 0.0);  // it is compressed
  EXPECT_LT(cv::mean(error)[0], 0.6);
  EXPECT_GT(cv::mean(rough_error)[0], cv::mean(error)[0]);
}

TEST(Jpeg, NeedsAnEightBitSensor) {
  SensorParams sensor = jpeg_sensor(90);
  sensor.bit_depth = 12;
  EXPECT_THROW(expose(test_radiance(), Exposure{}, sensor, 1, 0), std::invalid_argument);
  sensor = jpeg_sensor(101);
  EXPECT_THROW(expose(test_radiance(), Exposure{}, sensor, 1, 0), std::invalid_argument);
}

// Foam's pores and bumps shadow each other under a low lamp, not a high one.
TEST(RoughGround, FoamCastsSmallShadowsUnderALowLampOnly) {
  RenderSetup setup = small_setup();
  // A 20 mm view: 0.0625 mm pixels, cells of 0.031 mm, pores 4 to 10 cells across.
  setup.camera.fov_deg = 2.0 * std::atan(10.0 / 600.0) * 180.0 / std::numbers::pi;
  Scene scene = flat_scene(0.5);
  scene.extent_mm = {20.0, 15.0};
  scene.solids.push_back({ground_kind("foam", {-20, -15, 40, 30}, 3), Combine::Add, {}});
  const Renderer renderer(scene, setup);
  const auto cast_fraction = [&](double elevation) {
    const LampShading shading = renderer.shade(lamp_at(135.0, elevation, 500.0));
    return cv::countNonZero(shading.cast) / static_cast<double>(shading.cast.total());
  };
  const double low = cast_fraction(20.0);
  const double high = cast_fraction(80.0);
  RecordProperty("cast_fraction_20deg", std::to_string(low));
  RecordProperty("cast_fraction_80deg", std::to_string(high));
  EXPECT_GT(low, 0.02);
  EXPECT_LT(low, 0.3);
  EXPECT_LT(high, 1e-3);
  // The albedo texture: a few per cent spread around the foam's grey.
  cv::Scalar mean;
  cv::Scalar spread;
  cv::meanStdDev(renderer.surface().albedo, mean, spread);
  EXPECT_NEAR(mean[0], 0.5, 0.02);
  EXPECT_GT(spread[0] / mean[0], 0.02);
  EXPECT_LT(spread[0] / mean[0], 0.1);
}

}  // namespace
}  // namespace horizon::sim
