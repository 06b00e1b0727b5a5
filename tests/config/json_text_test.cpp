// What the technician sees when the file is not JSON, is empty, is missing,
// or repeats a key.

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "config_test_support.hpp"

namespace horizon::config::testing {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::SizeIs;

TEST(JsonText, InvalidJsonNamesLineAndColumn) {
  const auto issues = issues_of_text("{\n  \"format\": \"horizon-rig/1\",\n  \"name\": x\n}\n");
  ASSERT_THAT(issues, SizeIs(1));
  EXPECT_EQ(issues[0].path, "");
  EXPECT_THAT(issues[0].message, HasSubstr("invalid JSON at line 3, column 11: "));
  EXPECT_THAT(issues[0].message, HasSubstr("syntax error"));
  EXPECT_THAT(issues[0].message, ::testing::Not(HasSubstr("json.exception")));
}

TEST(JsonText, TrailingCommaIsInvalidJson) {
  const auto issues = issues_of_text("{\"format\": \"horizon-rig/1\",\n}");
  ASSERT_THAT(issues, SizeIs(1));
  EXPECT_THAT(issues[0].message, HasSubstr("invalid JSON at line 2, column 1: "));
}

// 100,000 nested `[` crashed check-config and horizond (issue 14, defect 4).
TEST(JsonText, NestingDeeperThan64LevelsIsRefusedWithItsPlace) {
  std::string text = example_text("rig.sim.json");
  const std::string position = "\"position_mm\": [0.0, 495.0, 495.0]";
  text.replace(text.find(position), position.size(),
               "\"position_mm\": " + std::string(100000, '[') + std::string(100000, ']'));
  // Lamp N is on line 5; its position's 62nd `[` is the 65th level.
  EXPECT_THAT(issues_of_text(text),
              ElementsAre(Issue("",
                                "invalid JSON at line 5, column 96: arrays and objects "
                                "nested deeper than 64 levels")));
}

// 1e309 escaped as nlohmann's out_of_range: exit 1 with its raw text (defect 5).
TEST(JsonText, ANumberBeyondADoubleIsRefusedWithItsPlace) {
  std::string text = example_text("rig.sim.json");
  const std::string gain = "\"gain\": 1.0";
  text.replace(text.find(gain), gain.size(), "\"gain\": 1e309");
  EXPECT_THAT(issues_of_text(text),
              ElementsAre(Issue("",
                                "invalid JSON at line 21, column 13: the number 1e309 is too "
                                "large (numbers must lie between -1.8e308 and 1.8e308)")));
}

TEST(JsonText, EmptyFile) {
  EXPECT_THAT(issues_of_text(" \n"),
              ElementsAre(Issue("", "the file is empty (expected a JSON object)")));
}

TEST(JsonText, CommentsAreAllowed) {
  std::string text = example_text("rig.sim.json");
  text.insert(text.find('{') + 1, "\n  // lamp N is the one by the door\n  /* block comment */");
  EXPECT_THAT(issues_of_text(text), SizeIs(0));
}

TEST(JsonText, ByteOrderMarkOfWindowsEditorsIsAccepted) {
  EXPECT_THAT(issues_of_text("\xEF\xBB\xBF" + example_text("rig.sim.json")), SizeIs(0));
}

TEST(JsonText, WindowsLineEndingsAreAccepted) {
  std::string text;
  for (char c : example_text("rig.sim.json"))
    text += c == '\n' ? std::string("\r\n") : std::string(1, c);
  EXPECT_THAT(issues_of_text(text), SizeIs(0));
}

TEST(JsonText, KeyGivenTwiceIsReportedWithItsPath) {
  std::string text = example_text("rig.sim.json");
  const std::string gain = "\"gain\": 1.0,";
  text.insert(text.find(gain), gain + " ");
  EXPECT_THAT(
      issues_of_text(text),
      ElementsAre(Issue("camera.gain",
                        "key given twice in one object (only the last value would be used)")));
}

TEST(JsonText, KeyGivenTwiceInsideAnArrayElement) {
  std::string text = example_text("rig.sim.json");
  const std::string channel = "\"relay_channel\": 3}";
  text.replace(text.find(channel), channel.size(), "\"relay_channel\": 3, \"relay_channel\": 3}");
  EXPECT_THAT(
      issues_of_text(text),
      ElementsAre(Issue("lamps[3].relay_channel",
                        "key given twice in one object (only the last value would be used)")));
}

TEST(JsonText, WholeNumbersWrittenWithAPointAreIntegers) {
  EXPECT_THAT(issues_of(edited("rig.sim.json", {set("/timing/lamp_settle_ms", 200.0)})), SizeIs(0));
}

TEST(LoadFile, MissingFileNamesTheFile) {
  try {
    load_rig_config("/nonexistent/rig.json");
    FAIL() << "a missing file should not load";
  } catch (const ConfigError& error) {
    EXPECT_EQ(error.source(), "/nonexistent/rig.json");
    EXPECT_THAT(error.issues(), ElementsAre(Issue("", "cannot read the rig config: no such file")));
    EXPECT_THAT(error.what(), HasSubstr("/nonexistent/rig.json"));
  }
}

TEST(LoadFile, DirectoryIsNotAFile) {
  try {
    load_rig_config(HORIZON_SOURCE_DIR "/config");
    FAIL() << "a directory should not load";
  } catch (const ConfigError& error) {
    EXPECT_THAT(error.issues(), ElementsAre(Issue("",
                                                  "cannot read the rig config: this is a "
                                                  "directory, not a file")));
  }
}

TEST(LoadFile, UnreadableFileSaysWhy) {
  if (::geteuid() == 0)
    GTEST_SKIP() << "running as root: every file is readable, so this cannot be tested";
  const auto file = std::filesystem::temp_directory_path() /
                    ("unreadable-rig-" + std::to_string(::getpid()) + ".json");
  std::ofstream(file) << "{}";
  std::filesystem::permissions(file, std::filesystem::perms::none);
  try {
    load_rig_config(file);
    ADD_FAILURE() << "an unreadable file should not load";
  } catch (const ConfigError& error) {
    EXPECT_THAT(error.issues(),
                ElementsAre(Issue("", "cannot read the rig config: Permission denied")));
  }
  std::filesystem::remove(file);
}

TEST(LoadFile, IssuesNameTheFileAsSource) {
  const auto file = std::filesystem::path(HORIZON_BINARY_DIR) / "broken-rig-for-test.json";
  {
    std::ofstream out(file);
    out << edited("rig.sim.json", {set("/api/port", 0)}).dump(2);
  }
  try {
    load_rig_config(file);
    FAIL() << "the broken copy should not load";
  } catch (const ConfigError& error) {
    EXPECT_EQ(error.source(), file.string());
    EXPECT_THAT(error.issues(),
                ElementsAre(Issue("api.port", "must be between 1 and 65535, got 0")));
  }
  std::filesystem::remove(file);
}

}  // namespace
}  // namespace horizon::config::testing
