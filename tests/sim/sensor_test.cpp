// The sensor: determinism, noise statistics, additivity of lamps, exposure, saturation.

#include <gtest/gtest.h>

#include "sim_test_support.hpp"

namespace horizon::sim {
namespace {

using testing::small_setup;

class SensorTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    renderer_ = std::make_unique<Renderer>(preset_scene("small-objects"), small_setup());
  }
  static void TearDownTestSuite() { renderer_.reset(); }
  static const Renderer& renderer() { return *renderer_; }

 private:
  static std::unique_ptr<Renderer> renderer_;
};

std::unique_ptr<Renderer> SensorTest::renderer_;

cv::Mat as_double(const cv::Mat& frame) {
  cv::Mat out;
  frame.convertTo(out, CV_64F, 1.0 / 65535.0);
  return out;
}

TEST_F(SensorTest, SameSeedGivesIdenticalImages) {
  const SensorParams sensor = sensor_preset(NoisePreset::Realistic);
  const cv::Mat a = expose(renderer().radiance(0), Exposure{}, sensor, 7, 3).image;
  const cv::Mat b = expose(renderer().radiance(0), Exposure{}, sensor, 7, 3).image;
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
}

// Another seed changes the noise only: the noise-free image is the same, and the
// difference of two noisy frames has zero mean and the variance the model predicts.
TEST_F(SensorTest, DifferentSeedChangesTheNoiseOnly) {
  SensorParams sensor = sensor_preset(NoisePreset::Realistic);
  sensor.bit_depth = 16;  // keep quantisation out of the variance
  const cv::Mat& radiance = renderer().radiance(0);
  const cv::Mat a = as_double(expose(radiance, Exposure{}, sensor, 1, 0).image);
  const cv::Mat b = as_double(expose(radiance, Exposure{}, sensor, 2, 0).image);
  const cv::Mat clean =
      as_double(expose(radiance, Exposure{}, sensor_preset(NoisePreset::None), 1, 0).image);
  const cv::Mat clean2 =
      as_double(expose(radiance, Exposure{}, sensor_preset(NoisePreset::None), 2, 0).image);
  EXPECT_EQ(cv::norm(clean, clean2, cv::NORM_INF), 0.0);
  const cv::Mat diff = a - b;
  // Per pixel, var(a - b) = 2 (S * FW + read^2) / FW^2 with S the clean signal.
  const double fw = sensor.full_well_electrons;
  const cv::Mat expected_var =
      2.0 * (clean * fw + sensor.read_noise_electrons * sensor.read_noise_electrons) / (fw * fw);
  cv::Mat normalised;
  cv::divide(diff.mul(diff), expected_var, normalised);
  const double n = static_cast<double>(diff.total());
  EXPECT_NEAR(cv::mean(normalised)[0], 1.0, 0.03);
  const double mean_sigma = std::sqrt(cv::mean(expected_var)[0] / n);
  EXPECT_LT(std::abs(cv::mean(diff)[0]), 4.0 * mean_sigma);
  EXPECT_NEAR(cv::mean(a)[0], cv::mean(clean)[0], 1e-3);
}

// Fixed-pattern noise belongs to the sensor: the same in every frame and for
// every noise seed, of the configured size, and gone from a ratio of two images.
TEST_F(SensorTest, FixedPatternIsTheSameInEveryFrame) {
  SensorParams sensor = sensor_preset(NoisePreset::None);
  sensor.prnu = 0.01;
  const cv::Mat& radiance = renderer().radiance(0);
  const cv::Mat a = as_double(expose(radiance, Exposure{}, sensor, 1, 0).image);
  const cv::Mat b = as_double(expose(radiance, Exposure{}, sensor, 2, 9).image);
  const cv::Mat clean =
      as_double(expose(radiance, Exposure{}, sensor_preset(NoisePreset::None), 1, 0).image);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  cv::Mat relative;
  cv::divide(a - clean, clean, relative);
  cv::Scalar mean, spread;
  cv::meanStdDev(relative, mean, spread, clean > 0.05);
  EXPECT_NEAR(spread[0], 0.01, 0.001);
  const cv::Mat half = as_double(expose(radiance, Exposure{10000.0, 1.0}, sensor, 3, 0).image);
  cv::Mat ratio;
  cv::divide(half, a, ratio);
  cv::meanStdDev(ratio, mean, spread, clean > 0.05);
  EXPECT_LT(spread[0], 2e-4) << "the pattern cancels in a ratio";
  sensor.pattern_seed = 2;
  EXPECT_GT(cv::norm(a, as_double(expose(radiance, Exposure{}, sensor, 1, 0).image), cv::NORM_INF),
            0.0);
}

TEST_F(SensorTest, DarkFrameShowsReadNoiseAndDsnu) {
  const SensorParams sensor = sensor_preset(NoisePreset::Realistic);
  const cv::Mat dark = cv::Mat::zeros(240, 320, CV_32FC1);
  SensorParams with_pedestal = sensor;
  with_pedestal.black_level = 0.02;  // keeps the noise off the clip at zero
  with_pedestal.bit_depth = 16;
  const cv::Mat frame = as_double(expose(dark, Exposure{}, with_pedestal, 1, 0).image);
  cv::Scalar mean, spread;
  cv::meanStdDev(frame, mean, spread);
  const double expected =
      std::hypot(sensor.read_noise_electrons, sensor.dsnu_electrons) / sensor.full_well_electrons;
  EXPECT_NEAR(mean[0], 0.02, 1e-5);
  EXPECT_NEAR(spread[0] / expected, 1.0, 0.05);
}

TEST_F(SensorTest, TwoLampsGiveTheSumOfSingleLampImages) {
  const SensorParams sensor = sensor_preset(NoisePreset::None);
  std::vector<bool> both(8, false);
  both[0] = both[3] = true;
  const cv::Mat sum = as_double(expose(renderer().radiance(both), Exposure{}, sensor, 1, 0).image);
  const cv::Mat n = as_double(expose(renderer().radiance(0), Exposure{}, sensor, 1, 0).image);
  const cv::Mat se = as_double(expose(renderer().radiance(3), Exposure{}, sensor, 1, 0).image);
  EXPECT_LT(cv::norm(sum, n + se, cv::NORM_INF), 2.0 / 65535.0);  // quantisation
  EXPECT_GT(cv::mean(sum)[0], 1.5 * cv::mean(n)[0]);
}

TEST_F(SensorTest, DoublingExposureDoublesTheSignal) {
  SensorParams sensor = sensor_preset(NoisePreset::None);
  sensor.black_level = 0.01;
  const cv::Mat one =
      as_double(expose(renderer().radiance(0), Exposure{10000.0, 1.0}, sensor, 1, 0).image) - 0.01;
  const cv::Mat two =
      as_double(expose(renderer().radiance(0), Exposure{20000.0, 1.0}, sensor, 1, 0).image) - 0.01;
  const cv::Mat gain =
      as_double(expose(renderer().radiance(0), Exposure{10000.0, 2.0}, sensor, 1, 0).image) - 0.01;
  EXPECT_LT(cv::norm(two, 2.0 * one, cv::NORM_INF), 3.0 / 65535.0);
  EXPECT_LT(cv::norm(gain, 2.0 * one, cv::NORM_INF), 3.0 / 65535.0);
}

TEST_F(SensorTest, SaturatesAtFullScaleAndCountsIt) {
  const ExposedFrame frame = expose(renderer().radiance(0), Exposure{20000.0, 4.0},
                                    sensor_preset(NoisePreset::None), 1, 0);
  double top = 0.0;
  cv::minMaxLoc(frame.image, nullptr, &top);
  EXPECT_EQ(top, 65535.0);
  EXPECT_EQ(frame.saturated_pixels, cv::countNonZero(frame.image == 65535));
  EXPECT_GT(frame.saturated_pixels, 1000);
}

TEST_F(SensorTest, QuantisesToTheBitDepth) {
  for (const int bits : {8, 10, 12}) {
    SensorParams sensor = sensor_preset(NoisePreset::None);
    sensor.bit_depth = bits;
    const cv::Mat image = expose(renderer().radiance(0), Exposure{}, sensor, 1, 0).image;
    const double step = 65535.0 / ((1 << bits) - 1);
    cv::Mat codes;
    image.convertTo(codes, CV_64F, 1.0 / step);
    double worst = 0.0;
    for (int i = 0; i < static_cast<int>(codes.total()); ++i) {
      const double c = codes.at<double>(i);
      worst = std::max(worst, std::abs(c - std::round(c)));
    }
    EXPECT_LT(worst * step, 0.51) << bits << " bits";
  }
}

TEST(Response, CurvesRoundTrip) {
  for (const ResponseCurve curve :
       {ResponseCurve::Linear, ResponseCurve::Srgb, ResponseCurve::Gamma}) {
    SensorParams sensor;
    sensor.response = curve;
    for (const double v : {0.0, 0.002, 0.18, 0.5, 1.0}) {
      EXPECT_NEAR(decode_response(encode_response(v, sensor), sensor), v, 1e-12);
    }
  }
  SensorParams srgb;
  srgb.response = ResponseCurve::Srgb;
  EXPECT_NEAR(encode_response(0.18, srgb), 0.4614, 1e-3);
}

TEST(Lamps, ImbalanceIsSeededAndBounded) {
  const auto a = with_imbalance(standard_lamps(), 0.1, 5);
  const auto b = with_imbalance(standard_lamps(), 0.1, 5);
  double spread = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].intensity, b[i].intensity);
    EXPECT_NEAR(a[i].intensity, 1.0, 0.1);
    spread = std::max(spread, std::abs(a[i].intensity - 1.0));
  }
  EXPECT_GT(spread, 0.02);
  EXPECT_NEAR(standard_lamps()[0].position_mm[1], 495.0, 0.5);  // DESIGN.md: N at (0, 495, 495)
}

}  // namespace
}  // namespace horizon::sim
