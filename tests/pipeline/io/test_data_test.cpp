// tests/data/{sessions,maps}/tiny are checked in for the command-line tests;
// they are what the fixtures here generate. Regenerate them with
//   HORIZON_REGENERATE_TEST_DATA=1 build/default/tests/horizon_pipeline_tests
// (add --gtest_filter=CheckedInTestData.* to run only these).

#include <gtest/gtest.h>

#include <cstdlib>

#include "fixtures.hpp"

namespace horizon::pipeline {
namespace {

using namespace horizon::pipeline::testing;
namespace fs = std::filesystem;

const fs::path kData = fs::path(HORIZON_SOURCE_DIR) / "tests/data";

bool regenerating() {
  return std::getenv("HORIZON_REGENERATE_TEST_DATA") != nullptr;
}

// Checksums depend on the PNG encoder's exact bytes, which may differ between
// zlib versions; the pixels and everything else must not.
SessionManifest without_checksums(SessionManifest manifest) {
  for (auto* refs : {&manifest.white, &manifest.target}) {
    for (auto& [lamp, ref] : *refs)
      ref.sha256.clear();
  }
  if (manifest.dark)
    manifest.dark->sha256.clear();
  if (manifest.geometry.checkerboard)
    manifest.geometry.checkerboard->sha256.clear();
  return manifest;
}

TEST(CheckedInTestData, TinySessionIsWhatTheFixturesGenerate) {
  const fs::path checked_in = kData / "sessions/tiny";
  if (regenerating()) {
    fs::remove_all(checked_in);
    write_session(checked_in, tiny_manifest(), tiny_images());
  }
  ScratchDir fresh;
  write_session(fresh.path(), tiny_manifest(), tiny_images());
  const Session expected = read_session(fresh.path());
  const Session actual = read_session(checked_in);
  EXPECT_EQ(without_checksums(actual.manifest), without_checksums(expected.manifest));
  for (const auto& [lamp, image] : expected.images.target)
    EXPECT_TRUE(identical(actual.images.target.at(lamp), image)) << lamp;
  for (const auto& [lamp, image] : expected.images.white)
    EXPECT_TRUE(identical(actual.images.white.at(lamp), image)) << lamp;
}

TEST(CheckedInTestData, TinyMapsAreWhatTheFixturesGenerate) {
  const fs::path checked_in = kData / "maps/tiny";
  if (regenerating()) {
    fs::remove_all(checked_in);
    write_maps(checked_in, tiny_maps());
  }
  ScratchDir fresh;
  write_maps(fresh.path(), tiny_maps());
  const Maps expected = read_maps(fresh.path());
  const Maps actual = read_maps(checked_in);
  ASSERT_EQ(actual.directions.size(), expected.directions.size());
  for (std::size_t i = 0; i < expected.directions.size(); ++i)
    EXPECT_EQ(cv::norm(actual.directions[i].elevation_deg, expected.directions[i].elevation_deg,
                       cv::NORM_INF),
              0.0);
  EXPECT_EQ(cv::norm(actual.normals, expected.normals, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(actual.albedo, expected.albedo, cv::NORM_INF), 0.0);
  EXPECT_EQ(actual.session_id, expected.session_id);
}

}  // namespace
}  // namespace horizon::pipeline
