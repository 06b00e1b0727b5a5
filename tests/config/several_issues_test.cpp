// Mistakes that rightly produce more than one issue, and the promise that
// every issue of a file is reported at once.

#include <gtest/gtest.h>

#include "config_test_support.hpp"

namespace horizon::config::testing {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::UnorderedElementsAre;

const std::string kAllEight = " (a bench has all eight: N, NE, E, SE, S, SW, W, NW)";

TEST(SeveralIssues, UnknownLampNameAlsoLeavesItsLampMissing) {
  const auto issues = issues_of(edited("rig.sim.json", {set("/lamps/7/name", "nw")}));
  EXPECT_THAT(issues,
              ElementsAre(Issue("lamps[7].name",
                                "unknown lamp name \"nw\" (expected N, NE, E, SE, S, SW, W or NW)"),
                          Issue("lamps", "missing lamp NW" + kAllEight)));
}

// The missing-lamp issue stays: it tells which lamp the broken entry should be.
TEST(SeveralIssues, LampThatIsNotAnObject) {
  const auto issues = issues_of(edited("rig.sim.json", {set("/lamps/7", "NW")}));
  EXPECT_THAT(issues, ElementsAre(Issue("lamps[7]", "expected an object, got a string"),
                                  Issue("lamps", "missing lamp NW" + kAllEight)));
}

TEST(SeveralIssues, LampWithoutAName) {
  const auto issues = issues_of(edited("rig.sim.json", {erase("/lamps/7/name")}));
  EXPECT_THAT(issues, ElementsAre(Issue("lamps[7].name", "missing required key"),
                                  Issue("lamps", "missing lamp NW" + kAllEight)));
}

TEST(SeveralIssues, DuplicateLampNameNamesTheFirstOne) {
  const Json north_again = {
      {"name", "N"}, {"position_mm", {0.0, 495.0, 495.0}}, {"relay_channel", 7}};
  const auto issues = issues_of(edited("rig.sim.json", {set("/lamps/7", north_again)}));
  EXPECT_THAT(issues,
              ElementsAre(Issue("lamps[7].name", "duplicate lamp name \"N\" (also lamps[0])"),
                          Issue("lamps", "missing lamp NW" + kAllEight)));
}

TEST(SeveralIssues, ChannelsBeyondASmallUsbBoard) {
  const auto issues =
      issues_of(edited("rig.usbrelay-libcamera.json", {set("/relays/usb-hid/channels", 4)}));
  const std::string bank =
      " is outside the relay bank (the usb-hid board has 4 relays, channels 0 to 3)";
  EXPECT_THAT(issues, ElementsAre(Issue("lamps[4].relay_channel", "channel 4" + bank),
                                  Issue("lamps[5].relay_channel", "channel 5" + bank),
                                  Issue("lamps[6].relay_channel", "channel 6" + bank),
                                  Issue("lamps[7].relay_channel", "channel 7" + bank)));
}

TEST(SeveralIssues, ChannelsBeyondTheGpioLines) {
  const auto issues =
      issues_of(edited("rig.gpio-v4l2.json", {set("/relays/gpio/lines", {5, 6, 13, 16, 19, 20}),
                                              set("/relays/gpio/active_low", true)}));
  const std::string bank =
      " is outside the relay bank (relays.gpio.lines lists 6 lines, channels 0 to 5)";
  EXPECT_THAT(issues, ElementsAre(Issue("lamps[6].relay_channel", "channel 6" + bank),
                                  Issue("lamps[7].relay_channel", "channel 7" + bank)));
}

TEST(SeveralIssues, SharedChannelIsReportedEvenWhenTheRelaysAreBroken) {
  const auto issues = issues_of(
      edited("rig.sim.json", {set("/lamps/4/relay_channel", 1), set("/relays/backend", "usb")}));
  EXPECT_THAT(
      issues,
      UnorderedElementsAre(
          Issue("relays.backend", "unknown backend \"usb\" (expected sim, gpio or usb-hid)"),
          Issue("lamps[4].relay_channel", "channel 1 is already used by lamp NE (lamps[1])")));
}

TEST(SeveralIssues, EveryIssueOfAFileAtOnce) {
  const auto issues = issues_of(edited(
      "rig.sim.json",
      {set("/lamps/3/position_mm", {350.0, -350.0}), set("/camera/sim/fovv", 40),
       set("/timing/lamp_settle_ms", "200"), set("/api/port", 0), set("/log_level", "loud")}));
  EXPECT_THAT(issues, UnorderedElementsAre(
                          Issue("lamps[3].position_mm", "expected 3 numbers, got 2"),
                          Issue("camera.sim.fovv", "unknown key"),
                          Issue("timing.lamp_settle_ms", "expected an integer, got a string"),
                          Issue("api.port", "must be between 1 and 65535, got 0"),
                          Issue("log_level",
                                "unknown log level \"loud\" (expected trace, debug, info, "
                                "warn, error, critical or off)")));
}

TEST(SeveralIssues, ErrorTextListsEveryIssueUnderTheSource) {
  try {
    parse_rig_config(edited("rig.sim.json", {set("/camera/gain", 0), set("/api/port", 0)}).dump(),
                     "bench.json");
    FAIL() << "the config should not load";
  } catch (const ConfigError& error) {
    EXPECT_EQ(error.source(), "bench.json");
    EXPECT_STREQ(error.what(),
                 "bench.json: 2 errors\n"
                 "  camera.gain: must be greater than 0, got 0\n"
                 "  api.port: must be between 1 and 65535, got 0");
  }
}

TEST(SeveralIssues, ASectionOfTheWrongTypeIsOneIssueNotOnePerKey) {
  const auto issues = issues_of(edited("rig.sim.json", {set("/camera", "sim")}));
  EXPECT_THAT(issues, ElementsAre(Issue("camera", "expected an object, got a string")));
}

TEST(SeveralIssues, AnotherFormatIsTheOnlyIssue) {
  const std::string session = R"({"format": "horizon-session/1", "id": "x", "lamps": []})";
  EXPECT_THAT(issues_of_text(session),
              ElementsAre(Issue("format",
                                "unsupported format \"horizon-session/1\" (this "
                                "version of horizon reads horizon-rig/1)")));
}

TEST(SeveralIssues, MissingFormatDoesNotStopTheOtherChecks) {
  const auto issues = issues_of(edited("rig.sim.json", {erase("/format"), set("/api/port", 0)}));
  EXPECT_THAT(issues, ElementsAre(Issue("format", "missing required key"),
                                  Issue("api.port", "must be between 1 and 65535, got 0")));
}

TEST(SeveralIssues, TopLevelMustBeAnObject) {
  EXPECT_THAT(issues_of_text("[1, 2]"), ElementsAre(Issue("", "expected an object, got an array")));
}

TEST(SeveralIssues, MessagesNameTheAcceptedValues) {
  const auto issues = issues_of(edited("rig.sim.json", {set("/camera/backend", "webcam")}));
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_THAT(issues[0].message, HasSubstr("sim, v4l2 or libcamera"));
}

}  // namespace
}  // namespace horizon::config::testing
