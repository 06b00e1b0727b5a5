// relight's light files as `horizon import` reads them (io/light_file.hpp).

#include "horizon/pipeline/io/light_file.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace horizon::pipeline {
namespace {

using ::testing::HasSubstr;

// The message of the ImportError `parse` throws, or "" when it throws none.
template <typename Parse>
std::string import_error_of(Parse&& parse) {
  try {
    parse();
  } catch (const ImportError& error) {
    return error.what();
  }
  return "";
}

constexpr double kLpTol = 1e-12;  // parsing is exact up to double rounding

TEST(LpFile, ReadsNamesAndUnitDirections) {
  const LightFile file = parse_lp("3\na.jpg 0 0.6 0.8\nb.jpg -0.6 0 0.8\nc.jpg 0 0 1\n", "x.lp");
  EXPECT_EQ(file.format, "lp");
  EXPECT_EQ(file.kind, LightKind::Directions);
  ASSERT_EQ(file.lights.size(), 3u);
  EXPECT_EQ(file.lights[1].image, "b.jpg");
  EXPECT_NEAR(file.lights[1].value[0], -0.6, kLpTol);
  EXPECT_NEAR(file.lights[1].value[2], 0.8, kLpTol);
  EXPECT_EQ(file.lights[2].where, "x.lp:4");
}

TEST(LpFile, AcceptsCommaDecimalsSpacesInNamesCrlfAndBlankLines) {
  const std::string text =
      "\xEF\xBB\xBF"
      "2\r\n"
      "my image  01.jpg\t0,6 0,0 0,8\r\n"
      "\r\n"
      "other one.tif +0.0 -0.6 0.8\r\n";
  const LightFile file = parse_lp(text, "x.lp");
  ASSERT_EQ(file.lights.size(), 2u);
  EXPECT_EQ(file.lights[0].image, "my image  01.jpg");
  EXPECT_NEAR(file.lights[0].value[0], 0.6, kLpTol);
  EXPECT_NEAR(file.lights[0].value[2], 0.8, kLpTol);
  EXPECT_EQ(file.lights[1].image, "other one.tif");
  EXPECT_NEAR(file.lights[1].value[1], -0.6, kLpTol);
  EXPECT_EQ(file.lights[1].where, "x.lp:4");  // the blank line still counts
}

TEST(LpFile, NormalisesDirectionsWithinTheTolerance) {
  const LightFile file = parse_lp("1\na.jpg 0 0.603 0.8\n", "x.lp");
  EXPECT_NEAR(cv::norm(file.lights[0].value), 1.0, kLpTol);
}

TEST(LpFile, CountMismatchNamesTheFileAndLine) {
  EXPECT_EQ(import_error_of([] { parse_lp("3\na.jpg 0 0 1\nb.jpg 0 0 1\n", "dome.lp"); }),
            "dome.lp:1: the file announces 3 lights but lists 2");
  EXPECT_EQ(import_error_of([] { parse_lp("1\na.jpg 0 0 1\nb.jpg 0 0 1\n", "dome.lp"); }),
            "dome.lp:3: more lights than the 1 the first line announces");
  EXPECT_THAT(import_error_of([] { parse_lp("three\na.jpg 0 0 1\n", "dome.lp"); }),
              HasSubstr("dome.lp:1: expected the number of lights"));
}

TEST(LpFile, RefusesNonUnitAndBelowHorizonDirections) {
  EXPECT_THAT(import_error_of([] { parse_lp("2\na.jpg 0 0 1\nb.jpg 0 0.5 0.5\n", "d.lp"); }),
              HasSubstr("d.lp:3: the direction (0, 0.5, 0.5) has length 0.707107; a light "
                        "direction must be a unit vector (length within 0.01 of 1)"));
  EXPECT_THAT(import_error_of([] { parse_lp("1\na.jpg 0 0.8 -0.6\n", "d.lp"); }),
              HasSubstr("d.lp:2: the direction (0, 0.8, -0.6) is not above the target plane"));
  EXPECT_THAT(import_error_of([] { parse_lp("1\na.jpg 1 0 0\n", "d.lp"); }),
              HasSubstr("d.lp:2: the direction (1, 0, 0) is not above the target plane"));
}

TEST(LpFile, RefusesUnreadableNumbersShortLinesAndDuplicates) {
  EXPECT_EQ(import_error_of([] { parse_lp("1\na.jpg 0 0.6x 0.8\n", "d.lp"); }),
            "d.lp:2: \"0.6x\" is not a number (the y of the direction)");
  EXPECT_THAT(import_error_of([] { parse_lp("1\n0 0.6 0.8\n", "d.lp"); }),
              HasSubstr("d.lp:2: expected \"filename x y z\""));
  EXPECT_EQ(import_error_of([] { parse_lp("2\na.jpg 0 0 1\na.jpg 0 0.6 0.8\n", "d.lp"); }),
            "d.lp:3: image \"a.jpg\" is listed twice (first at d.lp:2)");
}

TEST(DomeFile, ReadsDirectionalLights) {
  const LightFile file = parse_dome(R"({"label": "x", "domeDiameter": 800,
      "lightConfiguration": "directional",
      "directions": [{"x": 0, "y": 0.6, "z": 0.8}, {"x": 0.6, "y": 0, "z": 0.8},
                     {"x": 0, "y": 0, "z": 1}],
      "positions3d": [], "ledAdjust": []})",
                                    "r.dome");
  EXPECT_EQ(file.format, "dome");
  EXPECT_EQ(file.kind, LightKind::Directions);
  ASSERT_EQ(file.lights.size(), 3u);
  EXPECT_EQ(file.lights[0].image, "");
  EXPECT_NEAR(file.lights[1].value[0], 0.6, kLpTol);
  EXPECT_EQ(file.lights[2].where, "r.dome: directions[2]");
  ASSERT_TRUE(file.dome_diameter_mm.has_value());
  EXPECT_EQ(*file.dome_diameter_mm, 800.0);
}

TEST(DomeFile, ReadsLights3dPositionsInMm) {
  const LightFile file = parse_dome(R"({"lightConfiguration": "lights3d",
      "directions": [{"x": 0, "y": 0, "z": 1}],
      "positions3d": [{"x": 100, "y": -50, "z": 300}, {"x": -20, "y": 0, "z": 250.5}]})",
                                    "r.dome");
  EXPECT_EQ(file.kind, LightKind::PositionsMm);
  ASSERT_EQ(file.lights.size(), 2u);
  EXPECT_EQ(file.lights[0].value, cv::Vec3d(100, -50, 300));
  EXPECT_EQ(file.lights[1].value, cv::Vec3d(-20, 0, 250.5));
}

TEST(DomeFile, RefusesBadEntries) {
  EXPECT_EQ(import_error_of([] {
              parse_dome(R"({"lightConfiguration": "lights3d",
                "positions3d": [{"x": 1, "y": 2, "z": 3}, {"x": 1, "y": 2, "z": -3}]})",
                         "r.dome");
            }),
            "r.dome: positions3d[1]: the light at (1, 2, -3) mm is not above the target plane "
            "(z must be > 0)");
  EXPECT_EQ(import_error_of(
                [] { parse_dome(R"({"directions": [{"x": 0, "y": "a", "z": 1}]})", "r.dome"); }),
            "r.dome: directions[0].y: expected a number, got \"a\"");
  EXPECT_THAT(import_error_of([] {
                parse_dome(R"({"lightConfiguration": "lights3d", "directions": []})", "r.dome");
              }),
              HasSubstr("r.dome: positions3d: lightConfiguration \"lights3d\" needs a non-empty"));
  EXPECT_THAT(import_error_of([] { parse_dome(R"({"lightConfiguration": "x"})", "r.dome"); }),
              HasSubstr("r.dome: lightConfiguration: expected"));
  EXPECT_THAT(import_error_of([] { parse_dome("{,", "r.dome"); }), HasSubstr("r.dome: "));
}

}  // namespace
}  // namespace horizon::pipeline
