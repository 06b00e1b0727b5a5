// Relighting on analytic maps built in memory: flat or tilted normals, known
// albedo, horizon maps with known values per direction, the 0.1 mm/px test
// homography (origin at the image centre, y up). Expected values are worked
// out by hand from DESIGN.md's conventions.

#include "horizon/pipeline/relight.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>

#include "analytic_bench.hpp"
#include "horizon/pipeline/io/directions.hpp"

namespace horizon::pipeline {
namespace {

constexpr double kTolerance = 1e-4;
constexpr double kPi = 3.14159265358979323846;

double rad(double degrees) {
  return degrees * kPi / 180.0;
}
double deg(double radians) {
  return radians * 180.0 / kPi;
}

// horizon(k, col, row): elevation of direction k (index into kStandardDirections).
using HorizonPattern = std::function<float(int, int, int)>;

// Flat normals (0, 0, 1), albedo 0.5. The directions are stored NW first, N
// last, so a lookup by position instead of azimuth would fail.
Maps make_maps(cv::Size size, const HorizonPattern& horizon) {
  Maps maps;
  maps.width = size.width;
  maps.height = size.height;
  maps.homography_px_to_mm = testing::test_homography(size);
  maps.normals = cv::Mat(size, CV_32FC3, cv::Scalar(0.0, 0.0, 1.0));
  maps.albedo = cv::Mat(size, CV_32FC1, cv::Scalar(0.5));
  for (int k = static_cast<int>(kStandardDirections.size()) - 1; k >= 0; --k) {
    cv::Mat elevation(size, CV_32FC1);
    for (int row = 0; row < size.height; ++row) {
      for (int col = 0; col < size.width; ++col) {
        elevation.at<float>(row, col) = horizon(k, col, row);
      }
    }
    maps.directions.push_back({kStandardDirections[k].name, kStandardDirections[k].azimuth_deg,
                               elevation, "", nlohmann::json::object()});
  }
  return maps;
}

Maps constant_horizon_maps(cv::Size size, float horizon_deg) {
  return make_maps(size, [horizon_deg](int, int, int) { return horizon_deg; });
}

// Different in every direction and pixel.
float pattern(int k, int col, int row) {
  return static_cast<float>(5.0 + 10.0 * k + 0.25 * col + 0.125 * row);
}

const cv::Mat& map_of(const Maps& maps, const std::string& name) {
  for (const auto& direction : maps.directions) {
    if (direction.name == name) {
      return direction.elevation_deg;
    }
  }
  throw std::logic_error("no map " + name);
}

double max_difference(const cv::Mat& a, const cv::Mat& b) {
  return cv::norm(a, b, cv::NORM_INF);
}

RelightLight directional(double azimuth_deg, double elevation_deg) {
  RelightLight light;
  light.kind = RelightLight::Kind::directional;
  light.azimuth_deg = azimuth_deg;
  light.elevation_deg = elevation_deg;
  return light;
}

RelightLight positional(cv::Vec3d position_mm) {
  RelightLight light;
  light.kind = RelightLight::Kind::positional;
  light.position_mm = position_mm;
  return light;
}

const cv::Size kSize(41, 31);  // pixel (20, 15) is the world origin

TEST(HorizonToward, StandardAzimuthReturnsItsMapExactly) {
  const Maps maps = make_maps(kSize, pattern);
  for (const auto& direction : kStandardDirections) {
    const cv::Mat h = horizon_toward(maps, direction.azimuth_deg);
    EXPECT_EQ(max_difference(h, map_of(maps, direction.name)), 0.0) << direction.name;
  }
  EXPECT_EQ(max_difference(horizon_toward(maps, 360.0), map_of(maps, "N")), 0.0);
  EXPECT_EQ(max_difference(horizon_toward(maps, -45.0), map_of(maps, "NW")), 0.0);
  EXPECT_EQ(max_difference(horizon_toward(maps, 405.0), map_of(maps, "NE")), 0.0);
}

TEST(HorizonToward, HalfwayIsTheMeanOfTheNeighbours) {
  const Maps maps = make_maps(kSize, pattern);
  const cv::Mat mean = 0.5 * (map_of(maps, "N") + map_of(maps, "NE"));
  EXPECT_LT(max_difference(horizon_toward(maps, 22.5), mean), kTolerance);
  // 100 degrees: 10/45 of the way from E to SE.
  const cv::Mat e_se = (35.0 / 45.0) * map_of(maps, "E") + (10.0 / 45.0) * map_of(maps, "SE");
  EXPECT_LT(max_difference(horizon_toward(maps, 100.0), e_se), kTolerance);
}

TEST(HorizonToward, WrapsAroundBetweenNorthWestAndNorth) {
  const Maps maps = make_maps(kSize, pattern);
  const cv::Mat mean = 0.5 * (map_of(maps, "NW") + map_of(maps, "N"));
  EXPECT_LT(max_difference(horizon_toward(maps, 337.5), mean), kTolerance);
  EXPECT_LT(max_difference(horizon_toward(maps, -22.5), mean), kTolerance);
  // 350 degrees: 35/45 of the way from NW to N.
  const cv::Mat near_n = (10.0 / 45.0) * map_of(maps, "NW") + (35.0 / 45.0) * map_of(maps, "N");
  EXPECT_LT(max_difference(horizon_toward(maps, 350.0), near_n), kTolerance);
}

TEST(HorizonToward, MissingDirectionIsAnError) {
  Maps maps = make_maps(kSize, pattern);
  std::erase_if(maps.directions, [](const HorizonMap& d) { return d.name == "SE"; });
  try {
    horizon_toward(maps, 10.0);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("SE"), std::string::npos) << error.what();
  }
  maps.directions.clear();
  EXPECT_THROW(relight(maps, directional(0.0, 45.0)), std::invalid_argument);
}

TEST(Relight, FlatSurfaceLitGivesAlbedoTimesSinElevation) {
  const Maps maps = constant_horizon_maps(kSize, 0.0f);
  for (const double elevation : {5.0, 30.0, 60.0, 90.0}) {
    const RelitImage image = relight(maps, directional(123.0, elevation));
    const cv::Mat expected(kSize, CV_32FC1, cv::Scalar(0.5 * std::sin(rad(elevation))));
    EXPECT_LT(max_difference(image.radiance, expected), kTolerance) << elevation;
    EXPECT_EQ(cv::countNonZero(image.cast_shadow), 0);
    EXPECT_EQ(cv::countNonZero(image.attached), 0);
    EXPECT_EQ(cv::countNonZero(image.visibility != 1.0f), 0);
  }
}

TEST(Relight, DirectionalLightComesFromItsCompassBearing) {
  // A normal tilted 30 degrees toward bearing a is the direction of a light
  // from a at elevation 60 (n . l = 1), and turns away from a light from the
  // opposite bearing at elevation 20 (n . l = sin(20 - 30) < 0).
  Maps maps = constant_horizon_maps(kSize, 0.0f);
  for (const auto& direction : kStandardDirections) {
    const double a = rad(direction.azimuth_deg);
    const double tilt = rad(30.0);
    maps.normals.setTo(
        cv::Scalar(std::sin(a) * std::sin(tilt), std::cos(a) * std::sin(tilt), std::cos(tilt)));
    const RelitImage toward = relight(maps, directional(direction.azimuth_deg, 60.0));
    EXPECT_NEAR(toward.radiance.at<float>(3, 4), 0.5, kTolerance) << direction.name;
    EXPECT_EQ(toward.attached.at<uchar>(3, 4), 0) << direction.name;
    const RelitImage opposite = relight(maps, directional(direction.azimuth_deg + 180.0, 20.0));
    EXPECT_EQ(opposite.attached.at<uchar>(3, 4), 255) << direction.name;
    EXPECT_FLOAT_EQ(opposite.radiance.at<float>(3, 4), 0.0f) << direction.name;
  }
}

TEST(Relight, CastShadowWhereTheElevationIsBelowTheHorizon) {
  // Left half of the image: horizon 40 degrees in every direction; right half: 10.
  const Maps maps = make_maps(kSize, [](int, int col, int) { return col < 20 ? 40.0f : 10.0f; });
  RelightParams params;
  params.ambient = 0.1;
  const RelitImage image = relight(maps, directional(200.0, 30.0), params);
  for (int row = 0; row < kSize.height; row += 5) {
    for (int col = 0; col < kSize.width; ++col) {
      const bool shadowed = col < 20;
      EXPECT_EQ(image.cast_shadow.at<uchar>(row, col), shadowed ? 255 : 0) << col << "," << row;
      EXPECT_EQ(image.attached.at<uchar>(row, col), 0);
      EXPECT_FLOAT_EQ(image.visibility.at<float>(row, col), shadowed ? 0.0f : 1.0f);
      const double expected = shadowed ? 0.5 * 0.1 : 0.5 * (std::sin(rad(30.0)) + 0.1);
      EXPECT_NEAR(image.radiance.at<float>(row, col), expected, kTolerance);
    }
  }
}

TEST(Relight, ShadowTestUsesTheInterpolatedHorizon) {
  // N 20 degrees, NE 40, so toward 22.5 degrees the horizon is 30.
  const Maps maps = make_maps(kSize, [](int k, int, int) { return k == 0 ? 20.0f : 40.0f; });
  EXPECT_EQ(cv::countNonZero(relight(maps, directional(22.5, 29.9)).cast_shadow), kSize.area());
  EXPECT_EQ(cv::countNonZero(relight(maps, directional(22.5, 30.1)).cast_shadow), 0);
  EXPECT_EQ(cv::countNonZero(relight(maps, directional(0.0, 20.0)).cast_shadow), 0);
  EXPECT_EQ(cv::countNonZero(relight(maps, directional(45.0, 39.9)).cast_shadow), kSize.area());
}

TEST(Relight, SoftEdgeIsALinearRampAroundTheHorizon) {
  const Maps maps = constant_horizon_maps(kSize, 30.0f);
  RelightParams params;
  params.soft_edge_deg = 10.0;
  struct Case {
    double elevation;
    float visibility;
    uchar cast;
  };
  for (const Case& c :
       {Case{20.0, 0.0f, 255}, Case{25.0, 0.0f, 255}, Case{27.5, 0.25f, 255}, Case{30.0, 0.5f, 0},
        Case{33.0, 0.8f, 0}, Case{35.0, 1.0f, 0}, Case{50.0, 1.0f, 0}}) {
    const RelitImage image = relight(maps, directional(70.0, c.elevation), params);
    EXPECT_NEAR(image.visibility.at<float>(7, 9), c.visibility, kTolerance) << c.elevation;
    // The mask stays the hard test whatever the soft edge.
    EXPECT_EQ(image.cast_shadow.at<uchar>(7, 9), c.cast) << c.elevation;
    EXPECT_NEAR(image.radiance.at<float>(7, 9), 0.5 * std::sin(rad(c.elevation)) * c.visibility,
                kTolerance)
        << c.elevation;
  }
}

TEST(Relight, PositionalLightHasItsOwnElevationAtEveryPixel) {
  // Horizon 0 and flat normals: radiance = albedo * l_z = 0.5 * sin(elevation).
  const Maps maps = constant_horizon_maps(kSize, 0.0f);
  const RelitImage image = relight(maps, positional({30.0, 40.0, 50.0}));
  // Pixel (20, 15) is the origin: L - P = (30, 40, 50), |L - P| = 70.7107, l_z = 0.70711 (45 deg).
  EXPECT_NEAR(image.radiance.at<float>(15, 20), 0.5 * 0.707107, kTolerance);
  // Pixel (0, 0) is at (-2, 1.5) mm: L - P = (32, 38.5, 50), |L - P| = 70.7549, l_z = 0.706665.
  EXPECT_NEAR(image.radiance.at<float>(0, 0), 0.5 * 0.706665, kTolerance);
  // Pixel (40, 0) is at (2, 1.5) mm: L - P = (28, 38.5, 50), |L - P| = 69.0380, l_z = 0.724238.
  EXPECT_NEAR(image.radiance.at<float>(0, 40), 0.5 * 0.724238, kTolerance);
}

TEST(Relight, PositionalLightTakesEachPixelsOwnAzimuth) {
  // Horizon 5, 15, ... 75 degrees for N, NE, ... NW, and a soft edge so wide
  // (200 degrees) that visibility = (elevation - horizon) / 200 + 0.5 shows both.
  const Maps maps = make_maps(kSize, [](int k, int, int) { return 5.0f + 10.0f * k; });
  RelightParams params;
  params.soft_edge_deg = 200.0;
  const RelitImage image = relight(maps, positional({1.0, 1.0, 10.0}), params);
  const auto expected_visibility = [](double elevation, double horizon) {
    return (elevation - horizon) / 200.0 + 0.5;
  };
  // Centre (0, 0): L - P = (1, 1, 10): azimuth 45 (NE, horizon 15), elevation atan(10/sqrt 2).
  EXPECT_NEAR(image.visibility.at<float>(15, 20), expected_visibility(81.9505, 15.0), kTolerance);
  // Pixel (40, 15) at (2, 0): L - P = (-1, 1, 10): azimuth 315 (NW, 75), same elevation.
  EXPECT_NEAR(image.visibility.at<float>(15, 40), expected_visibility(81.9505, 75.0), kTolerance);
  // Pixel (0, 15) at (-2, 0): L - P = (3, 1, 10): azimuth atan2(3, 1) = 71.5651, between NE (15)
  // and E (25) at 26.5651/45, so horizon 20.9034; elevation atan(10/sqrt 10) = 72.4516.
  EXPECT_NEAR(image.visibility.at<float>(15, 0), expected_visibility(72.4516, 20.9034), kTolerance);
  // Pixel (20, 30) at (0, -1.5): L - P = (1, 2.5, 10): azimuth 21.8014, 21.8014/45 of N (5) to NE
  // (15), horizon 9.8448; elevation atan(10/sqrt 7.25) = 74.9300.
  EXPECT_NEAR(image.visibility.at<float>(30, 20), expected_visibility(74.9300, 9.8448), kTolerance);
  // The same worked out from the definitions at every pixel.
  for (int row = 0; row < kSize.height; ++row) {
    for (int col = 0; col < kSize.width; ++col) {
      const double lx = 1.0 - 0.1 * (col - 20);
      const double ly = 1.0 + 0.1 * (row - 15);
      const double elevation = deg(std::atan2(10.0, std::hypot(lx, ly)));
      double azimuth = deg(std::atan2(lx, ly));
      azimuth = azimuth < 0.0 ? azimuth + 360.0 : azimuth;
      const int k = static_cast<int>(azimuth / 45.0);
      const double t = azimuth / 45.0 - k;
      const double horizon = (5.0 + 10.0 * k) * (1.0 - t) + (5.0 + 10.0 * ((k + 1) % 8)) * t;
      ASSERT_NEAR(image.visibility.at<float>(row, col), expected_visibility(elevation, horizon),
                  kTolerance)
          << col << "," << row;
    }
  }
}

TEST(Relight, AttachedWhereATiltedNormalFacesAwayFromAPositionalLight) {
  // Left half: normals tilted 60 degrees toward the East; right half flat; one
  // pixel without a normal, stored as zero or read back from normals.png. The
  // lamp is low in the West, so the left half faces away.
  Maps maps = constant_horizon_maps(kSize, 80.0f);  // every lit pixel also in cast shadow
  const cv::Vec3f east(static_cast<float>(std::sin(rad(60.0))), 0.0f,
                       static_cast<float>(std::cos(rad(60.0))));
  maps.normals(cv::Rect(0, 0, 20, kSize.height)).setTo(cv::Scalar(east[0], east[1], east[2]));
  maps.normals.at<cv::Vec3f>(5, 30) = cv::Vec3f(0.0f, 0.0f, 0.0f);
  // What normals.png gives back for a zero normal: round(0.5 * 65535) / 65535 * 2 - 1.
  const float decoded_zero = static_cast<float>(32768.0 / 65535.0 * 2.0 - 1.0);
  maps.normals.at<cv::Vec3f>(6, 30) = cv::Vec3f(decoded_zero, decoded_zero, decoded_zero);
  RelightParams params;
  params.ambient = 0.2;
  const RelitImage image = relight(maps, positional({-50.0, 0.0, 20.0}), params);
  for (int row = 0; row < kSize.height; ++row) {
    for (int col = 0; col < kSize.width; ++col) {
      const bool away = col < 20 || (col == 30 && (row == 5 || row == 6));
      EXPECT_EQ(image.attached.at<uchar>(row, col), away ? 255 : 0) << col << "," << row;
      // Attached pixels are not counted as cast shadow, though the horizon hides the lamp.
      EXPECT_EQ(image.cast_shadow.at<uchar>(row, col), away ? 0 : 255) << col << "," << row;
      EXPECT_NEAR(image.radiance.at<float>(row, col), 0.5 * 0.2, kTolerance);
    }
  }
  // Also from a light the decoded zero's tiny components lean toward (n . l > 0).
  const RelitImage from_north = relight(maps, directional(0.0, 45.0), params);
  EXPECT_EQ(from_north.attached.at<uchar>(5, 30), 255);
  EXPECT_EQ(from_north.attached.at<uchar>(6, 30), 255);
  EXPECT_NEAR(from_north.radiance.at<float>(6, 30), 0.5 * 0.2, kTolerance);
}

TEST(Relight, LightAtOrBelowThePlaneIsAnError) {
  const Maps maps = constant_horizon_maps(kSize, 0.0f);
  EXPECT_THROW(relight(maps, directional(0.0, 0.0)), std::invalid_argument);
  EXPECT_THROW(relight(maps, directional(0.0, -10.0)), std::invalid_argument);
  EXPECT_THROW(relight(maps, directional(0.0, 90.5)), std::invalid_argument);
  EXPECT_THROW(relight(maps, positional({0.0, 0.0, 0.0})), std::invalid_argument);
  EXPECT_THROW(relight(maps, positional({10.0, 0.0, -1.0})), std::invalid_argument);
  EXPECT_NO_THROW(relight(maps, directional(0.0, 90.0)));
}

}  // namespace
}  // namespace horizon::pipeline
