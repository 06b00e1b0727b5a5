// Every malformed session folder gives a problem naming the file and saying
// what is wrong; these tests assert both.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "fixtures.hpp"
#include "horizon/pipeline/io/sha256.hpp"

namespace horizon::pipeline {
namespace {

using namespace horizon::pipeline::testing;
using ::testing::AllOf;
using ::testing::Contains;
using ::testing::ElementsAre;
using ::testing::Field;
using ::testing::HasSubstr;
using ::testing::IsEmpty;
using ::testing::SizeIs;
using json = nlohmann::json;
namespace fs = std::filesystem;

auto problem(const std::string& file, const std::string& text) {
  return AllOf(Field(&FormatProblem::file, file), Field(&FormatProblem::message, HasSubstr(text)));
}

std::vector<unsigned char> png_of(const cv::Mat& image) {
  std::vector<unsigned char> bytes;
  cv::imencode(".png", image, bytes);
  return bytes;
}

class SessionErrors : public ::testing::Test {
 protected:
  void SetUp() override { write_session(folder.path(), tiny_manifest(), tiny_images()); }

  void edit(const std::function<void(json&)>& change) {
    edit_json(folder / "session.json", change);
  }
  std::vector<FormatProblem> problems() const { return check_session(folder.path()); }

  ScratchDir folder;
};

TEST_F(SessionErrors, ASoundFolderHasNoProblems) {
  EXPECT_THAT(problems(), IsEmpty());
}

TEST_F(SessionErrors, MissingSessionJson) {
  fs::remove(folder / "session.json");
  EXPECT_THAT(problems(), Contains(problem("session.json", "missing: no session.json in")));
}

TEST_F(SessionErrors, MissingImageFile) {
  fs::remove(folder / "target/N.png");
  EXPECT_THAT(problems(),
              Contains(problem("target/N.png", "file not found (session.json lists it)")));
}

TEST_F(SessionErrors, FileThatIsNoImage) {
  replace_session_image(folder.path(), "/images/white/E", {'h', 'e', 'l', 'l', 'o'});
  EXPECT_THAT(problems(), Contains(problem("white/E.png", "not a PNG or TIFF image")));
}

TEST_F(SessionErrors, TruncatedPng) {
  auto bytes = read_bytes(folder / "white/E.png");
  bytes.resize(60);
  replace_session_image(folder.path(), "/images/white/E", bytes);
  EXPECT_THAT(problems(), Contains(problem("white/E.png", "cannot be decoded as an image")));
}

TEST_F(SessionErrors, WrongSizeNamesBothSizes) {
  replace_session_image(folder.path(), "/images/target/S",
                        png_of(cv::Mat(cv::Size(8, 6), CV_16UC1, cv::Scalar(100))));
  EXPECT_THAT(problems(), Contains(problem("target/S.png",
                                           "the image is 8x6 px, but white/N.png "
                                           "is 16x12 px")));
}

TEST_F(SessionErrors, TheOddImageOutIsBlamedNotTheOthers) {
  replace_session_image(folder.path(), "/images/white/N",
                        png_of(cv::Mat(cv::Size(8, 6), CV_16UC1, cv::Scalar(100))));
  EXPECT_THAT(problems(), ElementsAre(problem("white/N.png",
                                              "the image is 8x6 px, but "
                                              "white/NE.png is 16x12 px")));
}

TEST_F(SessionErrors, ColourImage) {
  replace_session_image(folder.path(), "/images/target/S",
                        png_of(cv::Mat(kTinySize, CV_8UC3, cv::Scalar(1, 2, 3))));
  EXPECT_THAT(problems(), Contains(problem("target/S.png",
                                           "the image is 8-bit colour (3 channels); "
                                           "expected 8- or 16-bit greyscale")));
}

TEST_F(SessionErrors, FloatImage) {
  std::vector<unsigned char> tiff;
  ASSERT_TRUE(cv::imencode(".tiff", cv::Mat(kTinySize, CV_32FC1, cv::Scalar(0.5)), tiff));
  replace_session_image(folder.path(), "/images/dark", tiff);
  EXPECT_THAT(problems(), Contains(problem("dark.png", "the image is 32-bit float greyscale")));
}

TEST_F(SessionErrors, BadJsonGivesLineAndColumn) {
  write_text(folder / "session.json", "{\n  \"format\": \"horizon-session/1\",\n  \"id\": ,\n}\n");
  EXPECT_THAT(problems(),
              Contains(problem("session.json", "invalid JSON at line 3, column 9: syntax error")));
}

// Nesting 100,000 deep crashed inspect, process and horizond (issue 14, defect
// 4): a homography that is not a matrix is quoted in its message, and that
// dump recursed once per level.
TEST_F(SessionErrors, NestingDeeperThan64LevelsIsRefused) {
  std::string text = read_text(folder / "session.json");
  const std::string geometry = "\"geometry\": {";
  text.insert(
      text.find(geometry) + geometry.size(),
      "\"homography_px_to_mm\": " + std::string(100000, '[') + std::string(100000, ']') + ",");
  write_text(folder / "session.json", text);
  EXPECT_THAT(problems(), Contains(problem("session.json",
                                           "arrays and objects nested deeper "
                                           "than 64 levels")));
  EXPECT_THROW(parse_session_manifest(text), FormatError);
}

// 1e309 escaped as nlohmann's out_of_range (issue 14, defect 5).
TEST_F(SessionErrors, ANumberBeyondADoubleIsRefused) {
  std::string text = read_text(folder / "session.json");
  const std::string gain = "\"gain\": ";
  text.insert(text.find(gain) + gain.size(), "1e309, \"was\": ");
  write_text(folder / "session.json", text);
  EXPECT_THAT(problems(), Contains(problem("session.json", "the number 1e309 is too large")));
  EXPECT_THROW(parse_session_manifest(text), FormatError);
}

TEST_F(SessionErrors, TopLevelNotAnObject) {
  write_text(folder / "session.json", "[1, 2]");
  EXPECT_THAT(problems(),
              Contains(problem("session.json", "expected a JSON object, got an array")));
}

TEST_F(SessionErrors, MissingRequiredKeyIsNamed) {
  edit([](json& session) { session["camera"].erase("gain"); });
  EXPECT_THAT(problems(),
              Contains(problem("session.json", "camera.gain: required key is missing")));
}

TEST_F(SessionErrors, WrongTypeIsNamed) {
  edit([](json& session) { session["camera"]["exposure_us"] = "fast"; });
  EXPECT_THAT(problems(), Contains(problem("session.json",
                                           "camera.exposure_us: expected a number, "
                                           "got a string")));
}

TEST_F(SessionErrors, BadPositionIsNamed) {
  edit([](json& session) { session["lamps"][3]["position_mm"] = {1.0, 2.0}; });
  EXPECT_THAT(problems(), Contains(problem("session.json",
                                           "lamps[3].position_mm: expected 3 "
                                           "numbers, got [1.0,2.0]")));
}

TEST_F(SessionErrors, LampBelowThePlane) {
  edit([](json& session) { session["lamps"][1]["position_mm"][2] = -10.0; });
  EXPECT_THAT(problems(), Contains(problem("session.json",
                                           "lamps[1].position_mm: the lamp is not "
                                           "above the target plane")));
}

TEST_F(SessionErrors, BadResponse) {
  edit([](json& session) { session["camera"]["response"] = "log"; });
  EXPECT_THAT(problems(), Contains(problem("session.json",
                                           "camera.response: expected \"linear\", "
                                           "\"srgb\" or {\"gamma\": number}")));
}

TEST_F(SessionErrors, UnknownFormatVersion) {
  edit([](json& session) { session["format"] = "horizon-session/3"; });
  EXPECT_THAT(problems(), ElementsAre(problem("session.json",
                                              "format: unsupported version "
                                              "\"horizon-session/3\"; this reader knows "
                                              "horizon-session/1 and horizon-session/2")));
}

TEST_F(SessionErrors, AMapsManifestIsNotASession) {
  edit([](json& session) { session["format"] = "horizon-maps/1"; });
  EXPECT_THAT(problems(), Contains(problem("session.json", "is not a session manifest")));
}

TEST_F(SessionErrors, RelativePathEscapingTheFolder) {
  edit([](json& session) { session["images"]["white"]["E"]["file"] = "../x.png"; });
  EXPECT_THAT(problems(), Contains(problem("session.json",
                                           "images.white.E.file: \"../x.png\" "
                                           "points outside the folder")));
}

TEST_F(SessionErrors, SneakyRelativePathEscapingTheFolder) {
  edit([](json& session) { session["images"]["white"]["E"]["file"] = "white/../../x.png"; });
  EXPECT_THAT(problems(), Contains(problem("session.json", "points outside the folder")));
}

TEST_F(SessionErrors, AbsolutePath) {
  edit([](json& session) { session["geometry"]["checkerboard"]["image"] = "/etc/passwd"; });
  EXPECT_THAT(problems(), Contains(problem("session.json",
                                           "geometry.checkerboard.image: "
                                           "\"/etc/passwd\" is an absolute path")));
}

TEST_F(SessionErrors, SymlinkLeadingOutside) {
  ScratchDir outside;
  fs::copy_file(folder / "target/N.png", outside / "N.png");
  fs::remove(folder / "target/N.png");
  fs::create_symlink(outside / "N.png", folder / "target/N.png");
  EXPECT_THAT(problems(), Contains(problem("target/N.png",
                                           "a symbolic link leads outside the "
                                           "folder")));
}

TEST_F(SessionErrors, SymlinkInsideTheFolderIsFine) {
  fs::rename(folder / "target/N.png", folder / "N-original.png");
  fs::create_symlink("../N-original.png", folder / "target/N.png");
  EXPECT_THAT(problems(), IsEmpty());
}

TEST_F(SessionErrors, ChecksumMismatchShowsBothAbbreviated) {
  const std::string recorded = sha256_file(folder / "target/N.png");
  auto bytes = read_bytes(folder / "target/N.png");
  bytes[bytes.size() / 2] ^= 0xff;
  write_bytes(folder / "target/N.png", bytes);
  const std::string actual = sha256_hex(bytes);
  EXPECT_THAT(problems(),
              Contains(problem("target/N.png", "sha256 mismatch: session.json says " +
                                                   recorded.substr(0, 12) + "..., the file's is " +
                                                   actual.substr(0, 12) + "...")));
}

TEST_F(SessionErrors, CheckerboardChecksumIsChecked) {
  edit([](json& session) { session["geometry"]["checkerboard"]["sha256"] = std::string(64, 'a'); });
  EXPECT_THAT(problems(), Contains(problem("checkerboard.png", "sha256 mismatch")));
}

TEST_F(SessionErrors, MalformedChecksum) {
  edit([](json& session) { session["images"]["white"]["S"]["sha256"] = "ABC"; });
  EXPECT_THAT(problems(), Contains(problem("session.json",
                                           "images.white.S.sha256: expected 64 "
                                           "lower-case hex digits, got \"ABC\"")));
}

TEST_F(SessionErrors, MissingLamp) {
  edit([](json& session) { session["lamps"].erase(7); });
  EXPECT_THAT(problems(),
              Contains(problem("session.json", "lamps: missing lamp(s) NW; all eight")));
}

TEST_F(SessionErrors, NonStandardLampName) {
  edit([](json& session) { session["lamps"][0]["name"] = "UP"; });
  EXPECT_THAT(problems(), Contains(problem("session.json",
                                           "lamps[0].name: \"UP\" is not a "
                                           "standard lamp name (N NE E SE S SW W "
                                           "NW)")));
}

TEST_F(SessionErrors, DuplicateLamp) {
  edit([](json& session) { session["lamps"][1]["name"] = "N"; });
  EXPECT_THAT(problems(), Contains(problem("session.json", "lamps: lamp N is listed twice")));
}

TEST_F(SessionErrors, ImageForAnUnknownLamp) {
  edit([](json& session) { session["images"]["target"]["UP"] = session["images"]["target"]["N"]; });
  EXPECT_THAT(problems(), Contains(problem("session.json",
                                           "images.target.UP: image for an unknown "
                                           "lamp \"UP\"")));
}

TEST_F(SessionErrors, CompleteSessionMissingATarget) {
  edit([](json& session) { session["images"]["target"].erase("SW"); });
  const auto found = problems();
  EXPECT_THAT(found, ElementsAre(problem("session.json", "images.target: no image for lamp SW")));
  EXPECT_EQ(found[0].kind, FormatProblem::Kind::Malformed);
  EXPECT_THROW(read_session(folder.path(), {.allow_incomplete = true}), FormatError);
}

TEST_F(SessionErrors, CompleteSessionMissingAWhiteReference) {
  edit([](json& session) { session["images"]["white"].erase("E"); });
  EXPECT_THAT(problems(),
              ElementsAre(problem("session.json", "images.white: no image for lamp E")));
}

TEST_F(SessionErrors, InterruptedSessionReportsMissingTargetsAsIncomplete) {
  edit([](json& session) {
    session["state"] = "interrupted";
    session["images"]["target"].erase("SW");
  });
  const auto found = problems();
  ASSERT_THAT(found, ElementsAre(problem("session.json",
                                         "images.target: no image for lamp SW (not "
                                         "captured yet: the session is "
                                         "interrupted)")));
  EXPECT_EQ(found[0].kind, FormatProblem::Kind::Incomplete);
  EXPECT_THROW(read_session(folder.path()), FormatError);
  EXPECT_EQ(read_session(folder.path(), {.allow_incomplete = true}).images.target.size(), 7u);
}

TEST_F(SessionErrors, BadState) {
  edit([](json& session) { session["state"] = "done"; });
  EXPECT_THAT(problems(), Contains(problem("session.json",
                                           "state: unknown state \"done\" "
                                           "(expected capturing, interrupted, "
                                           "complete or failed)")));
}

TEST_F(SessionErrors, BadCreatedTime) {
  edit([](json& session) { session["created"] = "yesterday"; });
  EXPECT_THAT(problems(), Contains(problem("session.json", "created: expected an ISO 8601 UTC")));
}

// std::regex matches by recursion, a few frames per character: a fraction of
// a second of 100,000 digits overflowed the stack (issue 14; recursion the
// nesting limit does not cover).
TEST_F(SessionErrors, ACreatedTimeWithAHundredThousandDigitsIsRefused) {
  edit([](json& session) {
    session["created"] = "2026-12-14T10:31:07." + std::string(100000, '1') + "Z";
  });
  EXPECT_THAT(problems(), Contains(problem("session.json", "created: expected an ISO 8601 UTC")));
}

TEST_F(SessionErrors, CreatedTimesMayHaveUpToNanoseconds) {
  edit([](json& session) { session["created"] = "2026-12-14T10:31:07.123456789Z"; });
  EXPECT_THAT(problems(), IsEmpty());
}

TEST_F(SessionErrors, HomographyNotThreeByThree) {
  edit([](json& session) { session["geometry"]["homography_px_to_mm"] = {{1, 0}, {0, 1}}; });
  EXPECT_THAT(problems(), Contains(problem("session.json",
                                           "geometry.homography_px_to_mm: expected "
                                           "a 3x3 matrix (3 rows of 3 numbers)")));
}

TEST_F(SessionErrors, HomographyWithANonNumber) {
  edit([](json& session) {
    session["geometry"]["homography_px_to_mm"] = {{1, 0, 0}, {0, "1", 0}, {0, 0, 1}};
  });
  EXPECT_THAT(problems(), Contains(problem("session.json", "expected a 3x3 matrix")));
}

TEST_F(SessionErrors, SingularHomography) {
  edit([](json& session) {
    session["geometry"]["homography_px_to_mm"] = {{1, 2, 3}, {2, 4, 6}, {0, 0, 1}};
  });
  EXPECT_THAT(problems(), Contains(problem("session.json",
                                           "geometry.homography_px_to_mm: the "
                                           "matrix is singular")));
}

TEST_F(SessionErrors, NoGeometryAtAll) {
  edit([](json& session) { session["geometry"] = json::object(); });
  EXPECT_THAT(problems(), Contains(problem("session.json",
                                           "geometry: needs a \"checkerboard\" "
                                           "block or a \"homography_px_to_mm\"")));
}

TEST_F(SessionErrors, BadInnerCorners) {
  edit([](json& session) { session["geometry"]["checkerboard"]["inner_corners"] = {9}; });
  EXPECT_THAT(problems(), Contains(problem("session.json",
                                           "geometry.checkerboard.inner_corners: "
                                           "expected [cols, rows]")));
}

TEST_F(SessionErrors, EveryProblemIsCollectedAndThrownTogether) {
  edit([](json& session) {
    session["state"] = "done";
    session["camera"].erase("gain");
  });
  fs::remove(folder / "dark.png");
  write_bytes(folder / "white/W.png", {1, 2, 3});
  const auto found = problems();
  EXPECT_THAT(found, SizeIs(5));  // state, gain, dark missing, W mismatch, W not an image
  try {
    read_session(folder.path());
    FAIL() << "read_session accepted a broken folder";
  } catch (const FormatError& error) {
    EXPECT_EQ(error.problems(), found);
    EXPECT_THAT(error.what(), HasSubstr("dark.png: file not found"));
    EXPECT_THAT(error.what(), HasSubstr("\nwhite/W.png: sha256 mismatch"));
  }
}

TEST(SessionManifestText, ParsesAndThrowsWithEveryProblem) {
  const std::string text = session_manifest_to_json(tiny_manifest()).dump();
  try {
    parse_session_manifest(text);
    FAIL() << "a manifest without image entries was accepted";
  } catch (const FormatError& error) {
    EXPECT_THAT(error.problems(), Contains(problem("session.json",
                                                   "images.white: no image for "
                                                   "lamp N")));
    EXPECT_THAT(error.problems(), Contains(problem("session.json",
                                                   "geometry.checkerboard.sha256: "
                                                   "expected 64 lower-case hex")));
  }
}

}  // namespace
}  // namespace horizon::pipeline
