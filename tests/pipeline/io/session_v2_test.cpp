// horizon-session/2: sessions of imported captures, with any three or more
// named lamps and possibly no white reference (docs/formats.md, "Versions").

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "fixtures.hpp"

namespace horizon::pipeline {
namespace {

using namespace horizon::pipeline::testing;
using ::testing::AllOf;
using ::testing::Contains;
using ::testing::Field;
using ::testing::HasSubstr;
using ::testing::IsEmpty;
using json = nlohmann::json;

auto v2_problem(const std::string& text) {
  return AllOf(Field(&FormatProblem::file, "session.json"),
               Field(&FormatProblem::message, HasSubstr(text)));
}

// `count` lamps L01... on a 40-degree ring at 500 mm, version 2, no white
// reference, no exposure or gain, and their target images.
Session ring_session(int count) {
  Session session;
  SessionManifest& m = session.manifest;
  m = tiny_manifest();
  m.format = kSessionFormatV2;
  m.white_reference = WhiteReference::None;
  m.dark.reset();
  m.camera.exposure_us = 0.0;
  m.camera.gain = 0.0;
  m.lamps.clear();
  const SessionImages tiny = tiny_images();
  session.images.checkerboard = tiny.checkerboard;
  for (int k = 0; k < count; ++k) {
    const std::string name = (k < 9 ? "L0" : "L") + std::to_string(k + 1);
    const double az = 2 * CV_PI * k / count;
    m.lamps.push_back({name, {383.0 * std::sin(az), 383.0 * std::cos(az), 321.4}, json::object()});
    m.lamps.back().extra["source_file"] = "IMG " + std::to_string(k) + ".jpg";
    session.images.target[name] = cv::Mat(kTinySize, CV_16UC1, cv::Scalar(1000 + k));
  }
  m.extra["import"] = {{"pick", "all"}, {"light_file_sha256", std::string(64, 'a')}};
  return session;
}

TEST(SessionV2, TwentyFourLampsWithoutWhiteRoundTrip) {
  ScratchDir folder;
  const Session session = ring_session(24);
  const SessionManifest written = write_session(folder.path(), session.manifest, session.images);
  const Session read = read_session(folder.path());
  EXPECT_EQ(read.manifest, written);
  EXPECT_EQ(read.manifest.format, "horizon-session/2");
  EXPECT_EQ(read.manifest.white_reference, WhiteReference::None);
  EXPECT_THAT(read.manifest.white, IsEmpty());
  EXPECT_THAT(read.images.white, IsEmpty());
  ASSERT_EQ(read.manifest.lamps.size(), 24u);
  EXPECT_EQ(read.manifest.lamps[23].name, "L24");
  EXPECT_EQ(read.manifest.lamps[5].extra.at("source_file"), "IMG 5.jpg");
  EXPECT_EQ(read.manifest.extra.at("import").at("pick"), "all");
  EXPECT_EQ(read.images.target.at("L17").at<std::uint16_t>(3, 4), 1016);
  // The manifest says so, and writes neither images.white nor unknown settings.
  const json text = json::parse(read_text(folder / "session.json"));
  EXPECT_EQ(text.at("white_reference"), "none");
  EXPECT_FALSE(text.at("images").contains("white"));
  EXPECT_FALSE(text.at("camera").contains("exposure_us"));
  EXPECT_FALSE(text.at("camera").contains("gain"));
}

TEST(SessionV2, WhiteImagesWhenTheManifestSaysImages) {
  ScratchDir folder;
  Session session = ring_session(3);
  session.manifest.white_reference = WhiteReference::Images;
  for (const auto& lamp : session.manifest.lamps)
    session.images.white[lamp.name] = cv::Mat(kTinySize, CV_16UC1, cv::Scalar(4000));
  write_session(folder.path(), session.manifest, session.images);
  const Session read = read_session(folder.path());
  EXPECT_EQ(read.manifest.white_reference, WhiteReference::Images);
  EXPECT_EQ(read.images.white.size(), 3u);
  EXPECT_EQ(json::parse(read_text(folder / "session.json")).at("white_reference"), "images");
}

class SessionV2Errors : public ::testing::Test {
 protected:
  void SetUp() override {
    const Session session = ring_session(4);
    write_session(folder.path(), session.manifest, session.images);
  }
  void edit(const std::function<void(json&)>& change) {
    edit_json(folder / "session.json", change);
  }
  std::vector<FormatProblem> problems() const { return check_session(folder.path()); }
  ScratchDir folder;
};

TEST_F(SessionV2Errors, TheWhiteReferenceMustBeStated) {
  EXPECT_THAT(problems(), IsEmpty());
  edit([](json& s) { s.erase("white_reference"); });
  EXPECT_THAT(problems(), Contains(v2_problem("white_reference: required key is missing")));
  edit([](json& s) { s["white_reference"] = "flat"; });
  EXPECT_THAT(
      problems(),
      Contains(v2_problem("white_reference: expected \"images\" or \"none\", got \"flat\"")));
}

TEST_F(SessionV2Errors, NoneMeansNoWhiteImages) {
  edit([](json& s) { s["images"]["white"] = s["images"]["target"]; });
  EXPECT_THAT(problems(), Contains(v2_problem("images.white: white_reference is \"none\", so "
                                              "there must be no white images")));
}

TEST_F(SessionV2Errors, LampsAreAtLeastThreeUniqueFileSafeNames) {
  edit([](json& s) {
    s["lamps"].erase(0);
    s["lamps"].erase(0);
  });
  EXPECT_THAT(problems(), Contains(v2_problem("lamps: needs at least 3 lamps, got 2")));
  edit([](json& s) { s["lamps"][0]["name"] = "../up"; });
  EXPECT_THAT(problems(), Contains(v2_problem("lamps[0].name: \"../up\" is not a lamp name")));
}

TEST_F(SessionV2Errors, EveryLampNeedsItsTargetAndNoOther) {
  edit([](json& s) { s["images"]["target"].erase("L03"); });
  EXPECT_THAT(problems(), Contains(v2_problem("images.target: no image for lamp L03")));
  edit([](json& s) { s["images"]["target"]["L09"] = s["images"]["target"]["L01"]; });
  EXPECT_THAT(problems(), Contains(v2_problem("images.target.L09: image for an unknown lamp "
                                              "\"L09\" (it is not in lamps)")));
}

// A version-1 manifest keeps every version-1 rule: the eight standard lamps,
// white images, exposure and gain.
TEST(SessionV1, KeepsItsRules) {
  ScratchDir folder;
  const Session session = ring_session(8);
  SessionManifest manifest = session.manifest;
  manifest.format = kSessionFormat;
  EXPECT_THROW(write_session(folder.path(), manifest, session.images), FormatError);
  try {
    write_session(folder.path(), manifest, session.images);
  } catch (const FormatError& error) {
    EXPECT_THAT(error.problems(), Contains(v2_problem("lamps[0].name: \"L01\" is not a standard "
                                                      "lamp name")));
    EXPECT_THAT(error.problems(),
                Contains(v2_problem("camera.exposure_us: must be greater than 0")));
  }
  // ...and writes no white_reference key, so version-1 bytes stay as they were.
  write_session(folder.path(), tiny_manifest(), tiny_images());
  EXPECT_FALSE(json::parse(read_text(folder / "session.json")).contains("white_reference"));
}

}  // namespace
}  // namespace horizon::pipeline
