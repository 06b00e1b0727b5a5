#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "fixtures.hpp"
#include "horizon/pipeline/io/sha256.hpp"

namespace horizon::pipeline {
namespace {

using namespace horizon::pipeline::testing;
using ::testing::Contains;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

void expect_same_images(const SessionImages& expected, const SessionImages& actual) {
  ASSERT_EQ(expected.white.size(), actual.white.size());
  ASSERT_EQ(expected.target.size(), actual.target.size());
  for (const auto& [lamp, image] : expected.white)
    EXPECT_TRUE(identical(image, actual.white.at(lamp))) << "white " << lamp;
  for (const auto& [lamp, image] : expected.target)
    EXPECT_TRUE(identical(image, actual.target.at(lamp))) << "target " << lamp;
  EXPECT_TRUE(identical(expected.dark, actual.dark));
  EXPECT_TRUE(identical(expected.checkerboard, actual.checkerboard));
}

TEST(SessionRoundTrip, WriteThenReadGivesTheSameManifestAndPixels) {
  ScratchDir folder;
  const SessionImages images = tiny_images();
  const SessionManifest written = write_session(folder.path(), tiny_manifest(), images);
  const Session read = read_session(folder.path());
  EXPECT_EQ(read.manifest, written);
  expect_same_images(images, read.images);
  EXPECT_TRUE(check_session(folder.path()).empty());
}

TEST(SessionRoundTrip, WritesTheDesignLayoutWithChecksumsOfTheBytesOnDisk) {
  ScratchDir folder;
  const SessionManifest written = write_session(folder.path(), tiny_manifest(), tiny_images());
  EXPECT_EQ(written.white.at("NE").file, "white/NE.png");
  EXPECT_EQ(written.target.at("SW").file, "target/SW.png");
  EXPECT_EQ(written.dark->file, "dark.png");
  EXPECT_EQ(written.geometry.checkerboard->image, "checkerboard.png");
  EXPECT_EQ(written.white.at("N").sha256, sha256_file(folder / "white/N.png"));
  EXPECT_EQ(written.geometry.checkerboard->sha256, sha256_file(folder / "checkerboard.png"));
  EXPECT_EQ(list_files(folder.path()).size(), 19u);  // 16 lamp images, dark, checkerboard, json
}

TEST(SessionRoundTrip, EightBitImagesStayEightBit) {
  ScratchDir folder;
  SessionImages images = tiny_images();
  for (auto& [lamp, image] : images.target)
    image.convertTo(image, CV_8U, 1.0 / 256);
  write_session(folder.path(), tiny_manifest(), images);
  const Session read = read_session(folder.path());
  EXPECT_EQ(read.images.target.at("E").type(), CV_8UC1);
  expect_same_images(images, read.images);
}

TEST(SessionRoundTrip, UnknownKeysAtEveryLevelAreKeptOnRewrite) {
  ScratchDir first;
  ScratchDir second;
  write_session(first.path(), tiny_manifest(), tiny_images());
  edit_json(first / "session.json", [](nlohmann::json& session) {
    session["operator"] = "kim";
    session["camera"]["model"] = "UVC 1080p";
    session["lamps"][2]["relay_channel"] = 5;
    session["images"]["white"]["N"]["captured_at"] = "2026-12-14T10:31:09Z";
    session["geometry"]["checkerboard"]["printed_by"] = "lab";
  });
  const Session read = read_session(first.path());
  EXPECT_EQ(read.manifest.extra["operator"], "kim");
  EXPECT_EQ(read.manifest.lamps[2].extra["relay_channel"], 5);
  write_session(second.path(), read.manifest, read.images);
  const auto rewritten = nlohmann::json::parse(read_text(second / "session.json"));
  EXPECT_EQ(rewritten, nlohmann::json::parse(read_text(first / "session.json")));
  EXPECT_EQ(read_session(second.path()).manifest, read.manifest);
}

TEST(SessionRoundTrip, ASecondWriteGivesByteIdenticalFiles) {
  ScratchDir first;
  ScratchDir second;
  write_session(first.path(), tiny_manifest(), tiny_images());
  const Session read = read_session(first.path());
  write_session(second.path(), read.manifest, read.images);
  const auto files = list_files(first.path());
  ASSERT_EQ(files, list_files(second.path()));
  for (const auto& file : files)
    EXPECT_EQ(read_bytes(first / file), read_bytes(second / file)) << file;
}

TEST(SessionRoundTrip, HomographyGeometryAndSrgbResponseRoundTrip) {
  ScratchDir folder;
  SessionManifest manifest = tiny_manifest();
  manifest.geometry.checkerboard.reset();
  manifest.geometry.homography_px_to_mm = cv::Matx33d(0.1, 0, -80, 0, -0.1, 60, 0, 0, 1);
  manifest.camera.response = {Response::Srgb, 1.0};
  manifest.dark.reset();
  SessionImages images = tiny_images();
  images.checkerboard.release();
  images.dark.release();
  const SessionManifest written = write_session(folder.path(), manifest, images);
  const Session read = read_session(folder.path());
  EXPECT_EQ(read.manifest, written);
  EXPECT_FALSE(read.manifest.dark);
  EXPECT_TRUE(read.images.dark.empty());
}

TEST(SessionRoundTrip, SixteenBitTiffImagesAreRead) {
  ScratchDir folder;
  write_session(folder.path(), tiny_manifest(), tiny_images());
  std::vector<unsigned char> tiff;
  const cv::Mat image = tiny_images().target.at("W");
  ASSERT_TRUE(cv::imencode(".tiff", image, tiff));
  edit_json(folder / "session.json",
            [](nlohmann::json& session) { session["images"]["target"]["W"]["file"] = "W.tiff"; });
  replace_session_image(folder.path(), "/images/target/W", tiff);
  EXPECT_TRUE(identical(read_session(folder.path()).images.target.at("W"), image));
}

TEST(SessionRoundTrip, IncrementalWritesMakeTheSameFolder) {
  ScratchDir whole;
  ScratchDir incremental;
  const SessionImages images = tiny_images();
  const SessionManifest written = write_session(whole.path(), tiny_manifest(), images);
  SessionManifest manifest = tiny_manifest();
  for (const auto& [lamp, image] : images.white)
    manifest.white[lamp] = write_session_image(incremental.path(), default_white_file(lamp), image);
  for (const auto& [lamp, image] : images.target)
    manifest.target[lamp] =
        write_session_image(incremental.path(), default_target_file(lamp), image);
  manifest.dark = write_session_image(incremental.path(), kDefaultDarkFile, images.dark);
  manifest.geometry.checkerboard->sha256 =
      write_session_image(incremental.path(), kDefaultCheckerboardFile, images.checkerboard).sha256;
  write_session_manifest(incremental.path(), manifest);
  EXPECT_EQ(read_session(incremental.path()).manifest, written);
}

TEST(SessionWrite, RefusesBadInputBeforeWritingAnything) {
  ScratchDir parent;
  const fs::path folder = parent / "session";
  SessionManifest manifest = tiny_manifest();
  manifest.state = "done";
  SessionImages images = tiny_images();
  images.white.erase("NW");
  images.target["E"] = cv::Mat(kTinySize, CV_8UC3, cv::Scalar(1, 2, 3));
  images.target["S"] = cv::Mat(cv::Size(8, 8), CV_16UC1, cv::Scalar(7));
  try {
    write_session(folder, manifest, images);
    FAIL() << "write_session accepted bad input";
  } catch (const FormatError& error) {
    EXPECT_THAT(error.what(), HasSubstr("target/E.png: images.target.E: expected a non-empty 8- "
                                        "or 16-bit greyscale image"));
    EXPECT_THAT(error.what(), HasSubstr("target/S.png: the image is 8x8 px, but the first image "
                                        "is 16x12 px"));
    EXPECT_THAT(error.what(), HasSubstr("session.json: state: unknown state \"done\""));
    EXPECT_THAT(error.what(), HasSubstr("session.json: images.white: no image for lamp NW"));
  }
  EXPECT_FALSE(fs::exists(folder));
}

TEST(SessionWrite, RefusesAManifestEntryWithoutItsImage) {
  ScratchDir folder;
  SessionManifest manifest = tiny_manifest();
  manifest.target["N"] = ImageRef{"elsewhere/N.png", ""};
  SessionImages images = tiny_images();
  images.target.erase("N");
  EXPECT_THROW(
      {
        try {
          write_session(folder.path(), manifest, images);
        } catch (const FormatError& error) {
          EXPECT_THAT(error.problems(),
                      Contains(FormatProblem{"elsewhere/N.png",
                                             "images.target.N is in the manifest, but no "
                                             "image was given to write"}));
          throw;
        }
      },
      FormatError);
  EXPECT_TRUE(list_files(folder.path()).empty());
}

TEST(SessionWrite, RefusesTextThatIsNotUtf8) {
  ScratchDir folder;
  SessionManifest manifest = tiny_manifest();
  manifest.id = "bad \xff id";
  try {
    write_session(folder.path(), manifest, tiny_images());
    FAIL() << "wrote a manifest that is not UTF-8";
  } catch (const FormatError& error) {
    EXPECT_THAT(error.what(), HasSubstr("session.json: cannot be written: "));
  }
  EXPECT_TRUE(list_files(folder.path()).empty());
}

TEST(SessionWrite, AnUnfinishedSessionMayLackTargets) {
  ScratchDir folder;
  SessionManifest manifest = tiny_manifest();
  manifest.state = "interrupted";
  SessionImages images = tiny_images();
  images.target.erase("W");
  images.target.erase("NW");
  write_session(folder.path(), manifest, images);
  EXPECT_THROW(read_session(folder.path()), FormatError);
  const Session read = read_session(folder.path(), {.allow_incomplete = true});
  EXPECT_EQ(read.images.target.size(), 6u);
  EXPECT_FALSE(read.manifest.target.contains("W"));
}

}  // namespace
}  // namespace horizon::pipeline
