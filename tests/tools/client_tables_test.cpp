// `horizon status` and `horizon sessions` as tables, and the SSE framing the
// job commands read.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "horizon/client/event_stream.hpp"
#include "horizon/client/info.hpp"

namespace horizon::client {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;
using ::testing::Not;

json capturing_status() {
  return json::parse(R"({
    "sequencer": {
      "state": "capturing", "job": "capture", "id": "2026-12-15T010203-small-objects",
      "step": "target under lamp NE", "lamp": "NE", "images_done": 3, "images_total": 9,
      "fraction": 0.4, "prompt": null,
      "last_job": {"job": "calibration", "id": "2026-12-15T000000", "state": "complete",
                   "failure": null}},
    "lamps": [
      {"name": "N", "channel": 0, "on": false, "on_hours": 0.25, "switch_ons": 12,
       "past_rated_life": false},
      {"name": "NE", "channel": 1, "on": true, "on_hours": 2001.5, "switch_ons": 40000,
       "past_rated_life": true}
    ],
    "calibration": {"id": "2026-12-15T000000", "age_s": 7260, "warning": false},
    "warnings": ["lamp NE is past its rated life of 2000 h"],
    "rig": "simulated bench", "version": "0.7.0"
  })");
}

TEST(ClientStatusTable, ShowsStateStepLampsHoursCalibrationAgeAndWarnings) {
  const std::string table = format_status(capturing_status());
  EXPECT_THAT(table, HasSubstr("0.7.0, rig: simulated bench"));
  EXPECT_THAT(table, HasSubstr("capturing (capture 2026-12-15T010203-small-objects)"));
  EXPECT_THAT(table, HasSubstr("target under lamp NE, 3/9 images, 40% of the job"));
  EXPECT_THAT(table, HasSubstr("calibration 2026-12-15T000000 complete"));
  EXPECT_THAT(table, HasSubstr("2026-12-15T000000, 2 h 1 min old"));
  EXPECT_THAT(table, HasSubstr("N     0        off           0.25"));
  EXPECT_THAT(table,
              HasSubstr("NE    1        ON         2001.50       40000  past its rated life"));
  EXPECT_THAT(table, HasSubstr("  - lamp NE is past its rated life of 2000 h"));
  EXPECT_THAT(table, Not(HasSubstr("prompt:")));
}

TEST(ClientStatusTable, APromptAndNoCalibrationAreSpelledOut) {
  // A flat status too, as from a daemon without the "sequencer" wrapper.
  json status = {
      {"state", "waiting_for_operator"},
      {"prompt", {{"id", 3}, {"kind", "place_target"}, {"message", "Place the target."}}},
      {"calibration", nullptr}};
  const std::string table = format_status(status);
  EXPECT_THAT(table, HasSubstr("prompt:      Place the target. [prompt 3"));
  EXPECT_THAT(table, HasSubstr("none: run `horizon calibrate`"));
}

TEST(ClientStatusTable, AgesReadAsATechnicianSaysThem) {
  EXPECT_EQ(format_age(42), "42 s");
  EXPECT_EQ(format_age(12 * 60 + 5), "12 min");
  EXPECT_EQ(format_age(3 * 3600 + 20 * 60), "3 h 20 min");
  EXPECT_EQ(format_age(9 * 86400 + 4 * 3600), "9 days 4 h");
}

TEST(ClientSessionsTable, ListsEachSessionWithItsStateAndWhatWentWrong) {
  const json sessions = json::parse(R"([
    {"id": "2026-12-15T020000-grooves", "state": "failed", "created": "2026-12-15T02:00:00Z",
     "failure": {"code": "camera_timeout", "message": "the camera sent no frame in 2 s"}},
    {"id": "2026-12-15T010000", "state": "interrupted", "created": "2026-12-15T01:00:00Z"}
  ])");
  const std::string table = format_sessions(sessions);
  EXPECT_THAT(table, HasSubstr("ID"));
  EXPECT_THAT(table, HasSubstr("2026-12-15T020000-grooves  failed"));
  EXPECT_THAT(table, HasSubstr("camera_timeout: the camera sent no frame in 2 s"));
  EXPECT_THAT(table, HasSubstr("resume with `horizon resume 2026-12-15T010000`"));
  EXPECT_EQ(format_sessions(json{{"sessions", sessions}}), table);
  EXPECT_THAT(format_sessions(json::array()), HasSubstr("no sessions yet"));
}

TEST(ClientSessionsTable, AnUnreadableOrDamagedSessionShowsWhatIsWrong) {
  const json sessions = json::parse(R"([
    {"id": "2026-12-15T020000-lost", "state": "damaged", "recorded_state": "complete",
     "created": "2026-12-15T02:00:00Z", "problem": "target/NE.png is missing"},
    {"id": "2026-12-15T010000-bad", "state": "unreadable", "created": null,
     "problem": "sessions/2026-12-15T010000-bad/session.json cannot be read:\nsession.json: not JSON"}
  ])");
  const std::string table = format_sessions(sessions);
  EXPECT_THAT(table, HasSubstr("2026-12-15T020000-lost  damaged"));
  EXPECT_THAT(table, HasSubstr("target/NE.png is missing (was complete)"));
  EXPECT_THAT(table, HasSubstr("2026-12-15T010000-bad   unreadable"));
  EXPECT_THAT(table, HasSubstr("session.json cannot be read:; session.json: not JSON\n"));
  EXPECT_EQ(troubled_sessions_summary(sessions),
            "1 unreadable, 1 damaged (see NOTE): restore their files from a backup, or delete "
            "them with DELETE /sessions/ID");
  EXPECT_EQ(troubled_sessions_summary(json::array()), "");
}

TEST(ClientSse, EventsSplitAnywhereComeOutWholeWithIdsAndJson) {
  const std::string wire =
      ": keep-alive\n\nid: 4\nevent: progress\ndata: {\"step\": \"dark frame\"}\n\n"
      "id: 5\r\nevent: prompt\r\ndata: {\"id\": 7,\r\ndata: \"message\": \"Place it.\"}\r\n\r\n";
  for (std::size_t split = 0; split <= wire.size(); ++split) {
    SseParser parser;
    std::vector<ServerEvent> events = parser.feed(std::string_view(wire).substr(0, split));
    for (auto& event : parser.feed(std::string_view(wire).substr(split))) {
      events.push_back(std::move(event));
    }
    ASSERT_EQ(events.size(), 2u) << "split at " << split;
    EXPECT_EQ(events[0].id, 4u);
    EXPECT_EQ(events[0].type, "progress");
    EXPECT_EQ(events[0].data, (json{{"step", "dark frame"}}));
    EXPECT_EQ(events[1].id, 5u);
    EXPECT_EQ(events[1].type, "prompt");
    EXPECT_EQ(events[1].data, (json{{"id", 7}, {"message", "Place it."}}));
  }
}

}  // namespace
}  // namespace horizon::client
