// Choosing the eight compass lights of a dome (io/compass_pick.hpp).

#include "horizon/pipeline/io/compass_pick.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace horizon::pipeline {
namespace {

cv::Vec3d unit_toward(double azimuth_deg, double elevation_deg) {
  const double az = azimuth_deg * CV_PI / 180.0;
  const double el = elevation_deg * CV_PI / 180.0;
  return {std::cos(el) * std::sin(az), std::cos(el) * std::cos(az), std::sin(el)};
}

constexpr double kAngleTol = 1e-9;  // degrees; the angles are computed, not measured

TEST(LightAngles, CompassAzimuthAndElevation) {
  const LightAngles east = light_angles({1, 0, 1});
  EXPECT_NEAR(east.azimuth_deg, 90.0, kAngleTol);
  EXPECT_NEAR(east.elevation_deg, 45.0, kAngleTol);
  EXPECT_NEAR(light_angles({0, -2, 1}).azimuth_deg, 180.0, kAngleTol);
  EXPECT_NEAR(light_angles({-1, 1, 0.5}).azimuth_deg, 315.0, kAngleTol);
  EXPECT_NEAR(light_angles(unit_toward(200.0, 33.0)).elevation_deg, 33.0, kAngleTol);
  EXPECT_NEAR(azimuth_difference_deg(350.0, 10.0), 20.0, kAngleTol);
}

// A 48-light dome: three rings of 16, at 20, 45 and 70 degrees of elevation.
// The 20-degree ring sits exactly on the compass azimuths (0, 22.5, ...), the
// 45-degree ring 0.4 degrees clockwise of them (less than half a degree: a
// tie after rounding, which elevation breaks), and the 70-degree ring
// halfway between them. The eight picks are the 45-degree ring's lights at
// 0.4, 45.4, ... 315.4: indices 16 + 2k.
TEST(CompassPick, PrefersTheNearestAzimuthThenTheElevationNearest45) {
  std::vector<cv::Vec3d> dome;
  for (int k = 0; k < 16; ++k)
    dome.push_back(unit_toward(22.5 * k, 20.0));
  for (int k = 0; k < 16; ++k)
    dome.push_back(unit_toward(22.5 * k + 0.4, 45.0));
  for (int k = 0; k < 16; ++k)
    dome.push_back(unit_toward(22.5 * k + 11.25, 70.0));
  const auto picks = pick_compass(dome);
  ASSERT_EQ(picks.size(), 8u);
  const char* names[] = {"N", "NE", "E", "SE", "S", "SW", "W", "NW"};
  for (int k = 0; k < 8; ++k) {
    SCOPED_TRACE(names[k]);
    EXPECT_EQ(picks[k].direction, names[k]);
    EXPECT_EQ(picks[k].light, static_cast<std::size_t>(16 + 2 * k));
    EXPECT_NEAR(picks[k].angles.azimuth_deg, 45.0 * k + 0.4, 1e-6);
    EXPECT_NEAR(picks[k].angles.elevation_deg, 45.0, 1e-6);
    EXPECT_NEAR(picks[k].off_deg, 0.4, 1e-6);
  }
}

// A whole degree nearer wins over a better elevation.
TEST(CompassPick, AzimuthComesBeforeElevation) {
  std::vector<cv::Vec3d> dome;
  for (int k = 0; k < 8; ++k)
    dome.push_back(unit_toward(45.0 * k + 3.0, 45.0));  // 3 degrees off, at 45
  dome.push_back(unit_toward(0.2, 15.0));               // on N, but low
  const auto picks = pick_compass(dome);
  EXPECT_EQ(picks[0].light, 8u);
  EXPECT_EQ(picks[1].light, 1u);
}

// Each light serves one direction: with two lights near N and none near NE,
// NE gets the second one, 35 degrees off (worth the caller's warning).
TEST(CompassPick, UsesEachLightOnce) {
  std::vector<cv::Vec3d> dome;
  for (double azimuth : {0.0, 10.0, 90.0, 135.0, 180.0, 225.0, 270.0, 315.0})
    dome.push_back(unit_toward(azimuth, 40.0));
  const auto picks = pick_compass(dome);
  EXPECT_EQ(picks[0].light, 0u);
  EXPECT_EQ(picks[1].light, 1u);
  EXPECT_NEAR(picks[1].off_deg, 35.0, 1e-6);
  EXPECT_GT(picks[1].off_deg, kCompassWarnDeg);
  for (int k = 2; k < 8; ++k)
    EXPECT_EQ(picks[k].light, static_cast<std::size_t>(k));
}

TEST(CompassPick, NeedsEightLights) {
  const std::vector<cv::Vec3d> few(7, cv::Vec3d(0, 0, 1));
  EXPECT_THROW(pick_compass(few), std::invalid_argument);
}

}  // namespace
}  // namespace horizon::pipeline
