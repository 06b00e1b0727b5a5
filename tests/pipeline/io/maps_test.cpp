#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "fixtures.hpp"

namespace horizon::pipeline {
namespace {

using namespace horizon::pipeline::testing;
using ::testing::AllOf;
using ::testing::Contains;
using ::testing::Field;
using ::testing::HasSubstr;
using json = nlohmann::json;
namespace fs = std::filesystem;

// One step of the 16-bit encodings, the tolerance of a round trip.
constexpr double kElevationStep = 90.0 / 65535;
constexpr double kNormalStep = 2.0 / 65535;

double max_difference(const cv::Mat& a, const cv::Mat& b) {
  return cv::norm(a, b, cv::NORM_INF);
}

auto problem(const std::string& file, const std::string& text) {
  return AllOf(Field(&FormatProblem::file, file), Field(&FormatProblem::message, HasSubstr(text)));
}

std::vector<FormatProblem> read_problems(const fs::path& folder) {
  try {
    read_maps(folder);
  } catch (const FormatError& error) {
    return error.problems();
  }
  return {};
}

TEST(MapsRoundTrip, ValuesSurviveWithinTheQuantisation) {
  ScratchDir folder;
  const Maps maps = tiny_maps();
  write_maps(folder.path(), maps);
  const Maps read = read_maps(folder.path());
  EXPECT_EQ(read.width, maps.width);
  EXPECT_EQ(read.height, maps.height);
  EXPECT_EQ(read.homography_px_to_mm, maps.homography_px_to_mm);
  ASSERT_EQ(read.directions.size(), 8u);
  for (std::size_t i = 0; i < maps.directions.size(); ++i) {
    EXPECT_EQ(read.directions[i].name, maps.directions[i].name);
    EXPECT_EQ(read.directions[i].azimuth_deg, maps.directions[i].azimuth_deg);
    EXPECT_EQ(read.directions[i].file, "horizon/" + maps.directions[i].name + ".png");
    EXPECT_LE(max_difference(read.directions[i].elevation_deg, maps.directions[i].elevation_deg),
              kElevationStep / 2 + 1e-6);
  }
  EXPECT_LE(max_difference(read.normals, maps.normals), kNormalStep / 2 + 1e-6);
  EXPECT_LE(max_difference(read.albedo, maps.albedo), maps.albedo_scale / 65535 / 2 + 1e-6);
  EXPECT_EQ(read.albedo_scale, maps.albedo_scale);
  EXPECT_EQ(read.session_id, maps.session_id);
  EXPECT_EQ(read.session_sha256, maps.session_sha256);
  EXPECT_EQ(read.pipeline_version, maps.pipeline_version);
  EXPECT_EQ(read.pipeline_parameters, maps.pipeline_parameters);
}

TEST(MapsRoundTrip, ASecondWriteGivesByteIdenticalFiles) {
  ScratchDir first;
  ScratchDir second;
  write_maps(first.path(), tiny_maps());
  write_maps(second.path(), read_maps(first.path()));
  const auto files = list_files(first.path());
  ASSERT_EQ(files.size(), 11u);  // 8 horizon maps, normals, albedo, maps.json
  ASSERT_EQ(files, list_files(second.path()));
  for (const auto& file : files)
    EXPECT_EQ(read_bytes(first / file), read_bytes(second / file)) << file;
}

TEST(MapsRoundTrip, UnknownKeysAreKeptOnRewrite) {
  ScratchDir first;
  ScratchDir second;
  write_maps(first.path(), tiny_maps());
  edit_json(first / "maps.json", [](json& maps) {
    maps["note"] = "bench 2";
    maps["albedo"]["units"] = "white reference";
    maps["directions"][0]["ridges"] = 17;
  });
  write_maps(second.path(), read_maps(first.path()));
  EXPECT_EQ(json::parse(read_text(second / "maps.json")),
            json::parse(read_text(first / "maps.json")));
}

TEST(MapsEncoding, FollowsTheDesignFormulas) {
  ScratchDir folder;
  Maps maps = tiny_maps();
  maps.directions.resize(1);
  maps.directions[0].elevation_deg.setTo(30.0f);
  maps.directions[0].elevation_deg.at<float>(0, 0) = 100.0f;  // clamped to 90
  maps.directions[0].elevation_deg.at<float>(0, 1) = -5.0f;   // clamped to 0
  maps.normals.setTo(cv::Scalar(1.0f, 0.0f, -1.0f));
  maps.albedo.setTo(1.0f);
  maps.albedo.at<float>(0, 0) = 3.0f;  // beyond albedo_scale 2: clamped
  write_maps(folder.path(), maps);
  const cv::Mat horizon = cv::imread((folder / "horizon/N.png").string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(horizon.at<std::uint16_t>(1, 1), 21845);  // 30/90 * 65535
  EXPECT_EQ(horizon.at<std::uint16_t>(0, 0), 65535);
  EXPECT_EQ(horizon.at<std::uint16_t>(0, 1), 0);
  // OpenCV reads colour as BGR: the file's R channel (index 2 here) holds n_x.
  const cv::Mat normals = cv::imread((folder / "normals.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(normals.type(), CV_16UC3);
  EXPECT_EQ(normals.at<cv::Vec3w>(5, 5), cv::Vec3w(0, 32768, 65535));
  const cv::Mat albedo = cv::imread((folder / "albedo.png").string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(albedo.at<std::uint16_t>(1, 1), 32768);  // 1.0 / 2.0 * 65535, rounded
  EXPECT_EQ(albedo.at<std::uint16_t>(0, 0), 65535);
}

TEST(MapsWrite, RefusesBadMapsBeforeWritingAnything) {
  ScratchDir parent;
  Maps maps = tiny_maps();
  maps.directions[1].elevation_deg.at<float>(2, 2) = std::numeric_limits<float>::quiet_NaN();
  maps.albedo = cv::Mat(cv::Size(4, 4), CV_32FC1, cv::Scalar(0.5));
  maps.directions[2].name = "UP";
  try {
    write_maps(parent / "maps", maps);
    FAIL() << "write_maps accepted bad maps";
  } catch (const FormatError& error) {
    EXPECT_THAT(error.problems(), Contains(problem("maps.json",
                                                   "directions[2].name: \"UP\" is not "
                                                   "a point of the 32-point compass")));
  }
  maps.directions[2].name = "E";
  try {
    write_maps(parent / "maps", maps);
    FAIL() << "write_maps accepted bad maps";
  } catch (const FormatError& error) {
    EXPECT_THAT(error.problems(),
                Contains(problem("horizon/NE.png", "horizon map NE contains NaN or infinite")));
    EXPECT_THAT(error.problems(), Contains(problem("albedo.png",
                                                   "the albedo map must be a 16x12 "
                                                   "px 1-channel float image")));
  }
  EXPECT_FALSE(fs::exists(parent / "maps"));
}

class MapsErrors : public ::testing::Test {
 protected:
  void SetUp() override { write_maps(folder.path(), tiny_maps()); }
  void edit(const std::function<void(json&)>& change) { edit_json(folder / "maps.json", change); }
  std::vector<FormatProblem> problems() const { return read_problems(folder.path()); }

  ScratchDir folder;
};

TEST_F(MapsErrors, MissingMapsJson) {
  fs::remove(folder / "maps.json");
  EXPECT_THAT(problems(), Contains(problem("maps.json", "missing: no maps.json in")));
}

// Nesting 100,000 deep and 1e309 crashed `horizon inspect` (issue 14, defects 4 and 5).
TEST_F(MapsErrors, NestingDeeperThan64LevelsIsRefused) {
  // A homography that is not a matrix is quoted in its message: that dump recursed.
  std::string text = read_text(folder / "maps.json");
  const std::string homography = "\"homography_px_to_mm\": ";
  text.insert(text.find(homography) + homography.size(),
              std::string(100000, '[') + std::string(100000, ']') + ", \"was\": ");
  write_text(folder / "maps.json", text);
  EXPECT_THAT(problems(),
              Contains(problem("maps.json", "arrays and objects nested deeper than 64 levels")));
  EXPECT_THROW(parse_maps_manifest(text), FormatError);
}

TEST_F(MapsErrors, ANumberBeyondADoubleIsRefused) {
  std::string text = read_text(folder / "maps.json");
  const std::string scale = "\"albedo_scale\": ";
  text.insert(text.find(scale) + scale.size(), "-1e309, \"was\": ");
  write_text(folder / "maps.json", text);
  EXPECT_THAT(problems(), Contains(problem("maps.json", "the number -1e309 is too large")));
}

TEST_F(MapsErrors, MissingImage) {
  fs::remove(folder / "horizon/SE.png");
  EXPECT_THAT(problems(),
              Contains(problem("horizon/SE.png", "file not found (maps.json lists it)")));
}

TEST_F(MapsErrors, SizeDiffersFromTheDeclaredOne) {
  cv::imwrite((folder / "albedo.png").string(), cv::Mat(cv::Size(8, 8), CV_16UC1, cv::Scalar(1)));
  EXPECT_THAT(problems(), Contains(problem("albedo.png",
                                           "the image is 8x8 px, but maps.json says "
                                           "16x12 px")));
}

TEST_F(MapsErrors, EightBitHorizonMap) {
  cv::imwrite((folder / "horizon/N.png").string(), cv::Mat(tiny_maps().albedo.size(), CV_8UC1));
  EXPECT_THAT(problems(), Contains(problem("horizon/N.png",
                                           "the image is 8-bit greyscale; expected "
                                           "16-bit greyscale")));
}

TEST_F(MapsErrors, GreyNormalMap) {
  cv::imwrite((folder / "normals.png").string(), cv::Mat(kTinySize, CV_16UC1, cv::Scalar(9)));
  EXPECT_THAT(problems(), Contains(problem("normals.png", "expected 16-bit RGB")));
}

TEST_F(MapsErrors, PathEscapingTheFolder) {
  edit([](json& maps) { maps["normals"]["file"] = "../normals.png"; });
  EXPECT_THAT(problems(), Contains(problem("maps.json",
                                           "normals.file: \"../normals.png\" points "
                                           "outside the folder")));
}

TEST_F(MapsErrors, WrongAzimuthForTheName) {
  edit([](json& maps) { maps["directions"][1]["azimuth_deg"] = 90; });
  EXPECT_THAT(problems(), Contains(problem("maps.json",
                                           "directions[1].azimuth_deg: direction NE "
                                           "has azimuth 45.0, not 90.0")));
}

TEST_F(MapsErrors, DuplicateDirection) {
  edit([](json& maps) { maps["directions"][1] = maps["directions"][0]; });
  EXPECT_THAT(problems(), Contains(problem("maps.json",
                                           "directions[1]: direction N is listed "
                                           "twice")));
}

TEST_F(MapsErrors, UnknownFormatVersion) {
  edit([](json& maps) { maps["format"] = "horizon-maps/7"; });
  EXPECT_THAT(problems(), Contains(problem("maps.json", "format: unsupported version")));
}

TEST_F(MapsErrors, BadSizeAndMissingKeys) {
  edit([](json& maps) {
    maps["width"] = 0;
    maps["session"].erase("sha256");
    maps["albedo"]["albedo_scale"] = -1;
  });
  const auto found = problems();
  EXPECT_THAT(found, Contains(problem("maps.json", "width: must be at least 1, got 0")));
  EXPECT_THAT(found, Contains(problem("maps.json", "session.sha256: required key is missing")));
  EXPECT_THAT(found, Contains(problem("maps.json", "albedo.albedo_scale: must be greater than 0")));
}

TEST_F(MapsErrors, SingularHomography) {
  edit([](json& maps) { maps["homography_px_to_mm"] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 1}}; });
  EXPECT_THAT(problems(), Contains(problem("maps.json",
                                           "homography_px_to_mm: the matrix is "
                                           "singular")));
}

}  // namespace
}  // namespace horizon::pipeline
