// `horizon import`'s work (io/import.hpp): a synthetic dome capture written
// with cv::imwrite into a scratch folder, imported, and read back.

#include "horizon/pipeline/io/import.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "fixtures.hpp"
#include "horizon/pipeline/io/luminance.hpp"
#include "horizon/pipeline/io/sha256.hpp"

namespace horizon::pipeline {
namespace {

using namespace horizon::pipeline::testing;
using ::testing::HasSubstr;
using ::testing::IsEmpty;
namespace fs = std::filesystem;

const cv::Size kDomeSize{32, 24};

struct DomeLight {
  double azimuth_deg;
  double elevation_deg;
};

cv::Vec3d dome_direction(const DomeLight& light) {
  const double az = light.azimuth_deg * CV_PI / 180.0;
  const double el = light.elevation_deg * CV_PI / 180.0;
  return {std::cos(el) * std::sin(az), std::cos(el) * std::cos(az), std::sin(el)};
}

// A 24-light dome: 12 lights at 30 degrees on azimuths 0, 30, ... 330, and 12
// at 50 degrees on 15, 45, ... 345. The compass picks are the 30-degree ring's
// lights on N, E, S, W (indices 0, 3, 6, 9) and the 50-degree ring's on NE,
// SE, SW, NW (azimuths 45, 135, 225, 315: indices 13, 16, 19, 22).
std::vector<DomeLight> dome24() {
  std::vector<DomeLight> lights;
  for (int k = 0; k < 12; ++k)
    lights.push_back({30.0 * k, 30.0});
  for (int k = 0; k < 12; ++k)
    lights.push_back({30.0 * k + 15.0, 50.0});
  return lights;
}
const std::size_t kCompassIndices[] = {0, 13, 3, 16, 6, 19, 9, 22};
const char* const kCompassNames[] = {"N", "NE", "E", "SE", "S", "SW", "W", "NW"};

std::string dome_image_name(std::size_t i) {
  return "IMG " + std::string(i < 9 ? "0" : "") + std::to_string(i + 1) + ".png";
}

// An 8-bit colour image per light (B, G, R differ, so luminance is tested).
cv::Mat dome_image(std::size_t i, cv::Size size = kDomeSize) {
  return cv::Mat(size, CV_8UC3, cv::Scalar(20 + i, 60 + 2 * i, 120 + 3 * i));
}

// The .lp of the dome, with comma decimals as some locales write them.
std::string dome_lp(const std::vector<DomeLight>& lights) {
  std::ostringstream lp;
  lp << lights.size() << "\r\n";
  for (std::size_t i = 0; i < lights.size(); ++i) {
    const cv::Vec3d d = dome_direction(lights[i]);
    std::ostringstream numbers;
    numbers.precision(17);  // so positions can be compared to 1e-6 mm
    numbers << d[0] << " " << d[1] << " " << d[2];
    std::string text = numbers.str();
    std::replace(text.begin(), text.end(), '.', ',');
    lp << dome_image_name(i) << " " << text << "\r\n";
  }
  return lp.str();
}

class Import : public ::testing::Test {
 protected:
  void SetUp() override {
    fs::create_directories(images);
    for (std::size_t i = 0; i < lights.size(); ++i)
      ASSERT_TRUE(cv::imwrite((images / dome_image_name(i)).string(), dome_image(i)));
    write_text(light_file, dome_lp(lights));
    request.images_dir = images;
    request.light_file = light_file;
    request.out = scratch / "session";
    request.mm_per_px = 0.1;
    request.created = "2027-01-02T03:04:05Z";
  }

  // The message of the ImportError an import throws, or "" when none.
  std::string import_error() {
    try {
      import_capture(request);
    } catch (const ImportError& error) {
      return error.what();
    }
    return "";
  }

  // Nothing of a failed import is left: no session, no hidden staging folder.
  void expect_nothing_written() {
    EXPECT_FALSE(fs::exists(request.out));
    for (const auto& entry : fs::directory_iterator(scratch.path()))
      EXPECT_FALSE(entry.path().filename().string().starts_with(".session")) << entry.path();
  }

  ScratchDir scratch;
  fs::path images = scratch / "images";
  fs::path light_file = scratch / "dome.lp";
  std::vector<DomeLight> lights = dome24();
  ImportRequest request;
};

// The .lp holds 17 digits and JSON round-trips doubles exactly, so 1e-6 mm
// at 1e6 mm allows only the rounding of the normalisation (~1e-10 mm).
constexpr double kPositionTolMm = 1e-6;

TEST_F(Import, CompassPicksTheEightAndTheSessionReadsBack) {
  const ImportReport report = import_capture(request);
  EXPECT_EQ(report.matched_by, "name");
  EXPECT_THAT(report.warnings, IsEmpty());
  const Session session = read_session(request.out);
  const SessionManifest& m = session.manifest;
  EXPECT_EQ(m.format, kSessionFormatV2);
  EXPECT_EQ(m.id, "session");
  EXPECT_EQ(m.white_reference, WhiteReference::None);
  EXPECT_THAT(session.images.white, IsEmpty());
  EXPECT_EQ(m.camera.response.kind, Response::Srgb);  // 8-bit images, no --response
  ASSERT_EQ(m.lamps.size(), 8u);
  for (std::size_t k = 0; k < 8; ++k) {
    SCOPED_TRACE(kCompassNames[k]);
    const std::size_t source = kCompassIndices[k];
    EXPECT_EQ(m.lamps[k].name, kCompassNames[k]);
    EXPECT_EQ(m.lamps[k].extra.at("source_file"), dome_image_name(source));
    EXPECT_EQ(m.lamps[k].extra.at("light"), "dome.lp:" + std::to_string(source + 2));
    const cv::Vec3d expected = dome_direction(lights[source]) * kDirectionalDistanceMm;
    EXPECT_LT(cv::norm(m.lamps[k].position_mm - expected), kPositionTolMm);
    const cv::Mat converted = session_luminance(dome_image(source), m.camera.response);
    EXPECT_EQ(cv::norm(session.images.target.at(kCompassNames[k]), converted, cv::NORM_INF), 0);
  }
  const auto& provenance = m.extra.at("import");
  EXPECT_EQ(provenance.at("light_file_sha256"), sha256_file(light_file));
  EXPECT_EQ(provenance.at("pick"), "compass");
  EXPECT_EQ(provenance.at("light_count"), 24);
  EXPECT_EQ(provenance.at("distance_mm"), kDirectionalDistanceMm);
  EXPECT_EQ(provenance.at("source_folder"), fs::absolute(images).lexically_normal().string());
  // The homography: origin at the image centre, y up, 0.1 mm per pixel.
  const cv::Matx33d h = *m.geometry.homography_px_to_mm;
  const cv::Vec3d centre = h * cv::Vec3d(15.5, 11.5, 1.0);
  EXPECT_NEAR(centre[0], 0.0, 1e-12);
  EXPECT_NEAR(centre[1], 0.0, 1e-12);
  const cv::Vec3d top_right = h * cv::Vec3d(31.0, 0.0, 1.0);
  EXPECT_NEAR(top_right[0], 1.55, 1e-12);
  EXPECT_NEAR(top_right[1], 1.15, 1e-12);
  // The originals are untouched (their bytes are what they were).
  EXPECT_TRUE(identical(cv::imread((images / dome_image_name(0)).string(), cv::IMREAD_UNCHANGED),
                        dome_image(0)));
}

TEST_F(Import, AllKeepsEveryLightInOrder) {
  request.pick = ImportPick::All;
  request.distance_mm = 600.0;
  import_capture(request);
  const Session session = read_session(request.out);
  ASSERT_EQ(session.manifest.lamps.size(), 24u);
  EXPECT_EQ(session.manifest.lamps[0].name, "L01");
  EXPECT_EQ(session.manifest.lamps[23].name, "L24");
  EXPECT_EQ(session.manifest.lamps[23].extra.at("source_file"), "IMG 24.png");
  EXPECT_LT(cv::norm(session.manifest.lamps[17].position_mm - dome_direction(lights[17]) * 600.0),
            kPositionTolMm);
  EXPECT_EQ(session.images.target.size(), 24u);
}

TEST_F(Import, WhiteReferenceFolder) {
  const fs::path white = scratch / "white";
  fs::create_directories(white);
  for (std::size_t i = 0; i < lights.size(); ++i)
    cv::imwrite((white / dome_image_name(i)).string(),
                cv::Mat(kDomeSize, CV_8UC3, cv::Scalar(200, 200, 200)));
  request.white_dir = white;
  import_capture(request);
  const Session session = read_session(request.out);
  EXPECT_EQ(session.manifest.white_reference, WhiteReference::Images);
  EXPECT_EQ(session.images.white.size(), 8u);
  EXPECT_EQ(session.manifest.lamps[1].extra.at("white_source_file"), "IMG 14.png");
  EXPECT_EQ(session.images.white.at("NE").at<std::uint16_t>(0, 0), 200 * 257);
}

TEST_F(Import, DomeLights3dMatchedByOrderWith16BitLinearImages) {
  fs::remove_all(images);
  fs::create_directories(images);
  std::string positions;
  for (int i = 0; i < 4; ++i) {
    cv::Mat image(kDomeSize, CV_16UC3, cv::Scalar(1000 * (i + 1), 2000, 3000));
    cv::imwrite((images / ("p" + std::to_string(i) + ".tif")).string(), image);
    positions += std::string(i ? "," : "") + "{\"x\": " + std::to_string(100 * i) +
                 ", \"y\": -50, \"z\": 300}";
  }
  light_file = scratch / "rig.dome";
  write_text(light_file,
             "{\"lightConfiguration\": \"lights3d\", \"positions3d\": [" + positions + "]}");
  request.light_file = light_file;
  request.pick = ImportPick::All;
  const ImportReport report = import_capture(request);
  EXPECT_EQ(report.matched_by, "order");
  const Session session = read_session(request.out);
  EXPECT_EQ(session.manifest.camera.response.kind, Response::Linear);
  EXPECT_EQ(session.manifest.lamps[3].position_mm, cv::Vec3d(300, -50, 300));
  EXPECT_EQ(session.manifest.lamps[3].extra.at("source_file"), "p3.tif");
  EXPECT_FALSE(session.manifest.extra.at("import").contains("distance_mm"));
  // Linear: Y = 0.0722 B + 0.7152 G + 0.2126 R on the 16-bit values.
  EXPECT_NEAR(session.images.target.at("L04").at<std::uint16_t>(0, 0),
              0.0722 * 4000 + 0.7152 * 2000 + 0.2126 * 3000, 1.0);
}

// JPEG is 8-bit and display-encoded: sRGB unless --response says otherwise.
TEST_F(Import, JpegIsSrgbUnlessTold) {
  fs::remove_all(images);
  fs::create_directories(images);
  std::string lp = "8\n";
  for (int k = 0; k < 8; ++k) {
    const std::string name = "c" + std::to_string(k) + ".JPG";
    ASSERT_TRUE(cv::imwrite((images / name).string(), dome_image(static_cast<std::size_t>(k))));
    const cv::Vec3d d = dome_direction({45.0 * k, 40.0});
    lp += name + " " + std::to_string(d[0]) + " " + std::to_string(d[1]) + " " +
          std::to_string(d[2]) + "\n";
  }
  write_text(light_file, lp);
  import_capture(request);
  const Session session = read_session(request.out);
  EXPECT_EQ(session.manifest.camera.response.kind, Response::Srgb);
  EXPECT_EQ(session.manifest.extra.at("import").at("response_from"), "default for 8-bit images");
  EXPECT_EQ(session.manifest.lamps[2].extra.at("source_file"), "c2.JPG");
  EXPECT_EQ(session.images.target.at("E").type(), CV_16UC1);

  request.out = scratch / "gamma";
  request.response = CameraResponse{Response::Gamma, 2.2};
  import_capture(request);
  const SessionManifest gamma = read_session(request.out).manifest;
  EXPECT_EQ(gamma.camera.response, (CameraResponse{Response::Gamma, 2.2}));
  EXPECT_EQ(gamma.extra.at("import").at("response_from"), "--response");
}

TEST_F(Import, AnImageOfAnotherSizeIsRefusedAndNothingIsWritten) {
  cv::imwrite((images / dome_image_name(13)).string(), dome_image(13, {30, 24}));
  EXPECT_EQ(import_error(), (images / dome_image_name(13)).string() +
                                ": the image is 30x24 px, but " +
                                (images / dome_image_name(0)).string() +
                                " is 32x24 px (all images of a session must be the same size)");
  expect_nothing_written();
}

TEST_F(Import, AMissingImageNamesTheLightFileLine) {
  fs::remove(images / dome_image_name(5));
  EXPECT_THAT(import_error(), HasSubstr("dome.lp:7: image \"IMG 06.png\" is missing from"));
  expect_nothing_written();
}

TEST_F(Import, NamesThatMatchNothingFallBackToOrder) {
  std::string lp = dome_lp(lights);
  for (std::size_t at; (at = lp.find("IMG ")) != std::string::npos;)
    lp.replace(at, 4, "shot_");
  write_text(light_file, lp);
  EXPECT_EQ(import_capture(request).matched_by, "order");
  fs::remove_all(request.out);
  fs::remove(images / dome_image_name(0));
  EXPECT_THAT(import_error(), HasSubstr("dome.lp: lists 24 lights, but"));
  EXPECT_THAT(import_error(), HasSubstr("holds 23 images"));
}

TEST_F(Import, AnExistingSessionIsNeverReplaced) {
  fs::create_directories(request.out);
  EXPECT_THAT(import_error(), HasSubstr("already exists"));
  EXPECT_TRUE(fs::is_empty(request.out));
}

}  // namespace
}  // namespace horizon::pipeline
