// Corrupt records are shown, not hidden (issue 14, defect 8): an unreadable
// session is listed with its reason, can be deleted, and resume answers 409
// session_unreadable (never 500); a session whose image is missing is damaged,
// not complete; a corrupt calibration.json is "unreadable", not "no
// calibration yet"; and no message reveals the state directory's path.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "routes_fixtures.hpp"

namespace horizon::daemon::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using ::testing::HasSubstr;
using ::testing::Not;

class RoutesDamagedRecords : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    daemon_ = new DaemonUnderTest();
    calibration_ = daemon_->calibrate();
    intact_ = daemon_->capture("intact");
  }
  static void TearDownTestSuite() {
    delete daemon_;
    daemon_ = nullptr;
  }

  static DaemonUnderTest& daemon() { return *daemon_; }
  static fs::path state_dir() { return daemon_->dir() / "state"; }
  static fs::path session_folder(const std::string& id) { return state_dir() / "sessions" / id; }

  // A copy of the complete session under another id, for a test to damage.
  static std::string copy_of_intact(const std::string& id) {
    fs::copy(session_folder(intact_), session_folder(id), fs::copy_options::recursive);
    json manifest = read_json(session_folder(id) / "session.json");
    manifest["id"] = id;
    write_json(session_folder(id) / "session.json", manifest);
    return id;
  }

  static json listed(const std::string& id) {
    const json reply = body_of(daemon().get("/sessions"));
    for (const json& session : reply["sessions"]) {
      if (session["id"] == id) {
        return session;
      }
    }
    ADD_FAILURE() << id << " is not listed: " << reply.dump();
    return json::object();
  }

  // Neither the message nor anything else in the reply names the state directory.
  static void expect_no_state_dir(const httplib::Result& result) {
    ASSERT_TRUE(result);
    EXPECT_THAT(result->body, Not(HasSubstr(daemon_->dir().string())));
  }

  static DaemonUnderTest* daemon_;
  static std::string calibration_;
  static std::string intact_;
};

DaemonUnderTest* RoutesDamagedRecords::daemon_ = nullptr;
std::string RoutesDamagedRecords::calibration_;
std::string RoutesDamagedRecords::intact_;

TEST_F(RoutesDamagedRecords, AnUnreadableSessionIsListedWithItsReason) {
  const std::string id = copy_of_intact("2026-01-01T000000-truncated");
  write_text(session_folder(id) / "session.json", "{\"format\": \"horizon-session/1\", \"id\"");
  const json session = listed(id);
  EXPECT_EQ(session["state"], "unreadable");
  EXPECT_THAT(session["problem"].get<std::string>(),
              HasSubstr("sessions/" + id + "/session.json cannot be read"));
  EXPECT_EQ(listed(intact_)["state"], "complete") << "the others are listed as before";
  const httplib::Result one = daemon().get("/sessions/" + id);
  EXPECT_EQ(one->status, 200);
  EXPECT_EQ(body_of(one)["state"], "unreadable");
  EXPECT_TRUE(body_of(one)["manifest"].is_null());
  expect_no_state_dir(daemon().get("/sessions"));
  expect_no_state_dir(one);
}

TEST_F(RoutesDamagedRecords, ResumingAnUnreadableSessionIsAConflictWithTheReason) {
  const std::string id = copy_of_intact("2026-01-01T000000-garbled");
  write_text(session_folder(id) / "session.json", "not json at all");
  const httplib::Result resumed = daemon().post("/sessions/" + id + "/resume");
  expect_error(resumed, 409, "session_unreadable");
  EXPECT_THAT(body_of(resumed)["message"].get<std::string>(),
              HasSubstr("sessions/" + id + "/session.json cannot be read"));
  expect_no_state_dir(resumed);
}

TEST_F(RoutesDamagedRecords, AnUnreadableSessionCanBeDeleted) {
  const std::string id = copy_of_intact("2026-01-01T000000-doomed");
  write_text(session_folder(id) / "session.json", "");
  const httplib::Result deleted = daemon().del("/sessions/" + id);
  ASSERT_EQ(deleted->status, 200) << deleted->body;
  EXPECT_FALSE(fs::exists(session_folder(id)));
  EXPECT_EQ(daemon().get("/sessions/" + id)->status, 404);
}

TEST_F(RoutesDamagedRecords, ACompleteSessionWithADeletedTargetIsDamagedNotComplete) {
  const std::string id = copy_of_intact("2026-01-01T000000-lost-a-target");
  fs::remove(session_folder(id) / "target/NE.png");
  const json session = listed(id);
  EXPECT_EQ(session["state"], "damaged");
  EXPECT_EQ(session["recorded_state"], "complete");
  EXPECT_EQ(session["problem"], "target/NE.png is missing");
  const httplib::Result resumed = daemon().post("/sessions/" + id + "/resume");
  expect_error(resumed, 409, "session_damaged");
  EXPECT_THAT(body_of(resumed)["message"].get<std::string>(), HasSubstr("target/NE.png"));
}

TEST_F(RoutesDamagedRecords, AnImageOfAnotherSizeIsDamagedToo) {
  const std::string id = copy_of_intact("2026-01-01T000000-truncated-image");
  const fs::path image = session_folder(id) / "dark.png";
  fs::resize_file(image, fs::file_size(image) / 2);
  EXPECT_EQ(listed(id)["state"], "damaged");
  EXPECT_THAT(listed(id)["problem"].get<std::string>(), HasSubstr("dark.png is "));
}

TEST_F(RoutesDamagedRecords, AnImageChangedAtItsSizeIsFoundByResume) {
  // The listing only compares sizes (a stat per image); resume reads every
  // image and checks its sha256 before anything is captured.
  const std::string id = copy_of_intact("2026-01-01T000000-bit-flip");
  json manifest = read_json(session_folder(id) / "session.json");
  manifest["state"] = "interrupted";
  write_json(session_folder(id) / "session.json", manifest);
  const fs::path image = session_folder(id) / "target/S.png";
  std::string bytes = read_text(image);
  bytes[bytes.size() - 20] = static_cast<char>(bytes[bytes.size() - 20] ^ 1);
  fs::remove(image);
  write_text(image, bytes);
  EXPECT_EQ(listed(id)["state"], "interrupted");
  const httplib::Result resumed = daemon().post("/sessions/" + id + "/resume");
  expect_error(resumed, 409, "session_damaged");
  EXPECT_THAT(body_of(resumed)["message"].get<std::string>(),
              HasSubstr("target/S.png no longer holds the image that was stored"));
  EXPECT_EQ(read_json(session_folder(id) / "session.json")["state"], "interrupted");
}

TEST_F(RoutesDamagedRecords, ACorruptCalibrationIsUnreadableNotAbsent) {
  const fs::path file = state_dir() / "calibrations" / calibration_ / "calibration.json";
  const std::string good = read_text(file);
  write_text(file, good.substr(0, good.size() / 2));
  const json status = daemon().status();
  EXPECT_EQ(status["calibration"]["id"], calibration_);
  EXPECT_EQ(status["calibration"]["state"], "unreadable");
  EXPECT_THAT(status["calibration"]["warning"].get<std::string>(),
              HasSubstr("calibration " + calibration_ + " is unreadable: calibrations/" +
                        calibration_ + "/calibration.json cannot be read"));
  const json sets = body_of(daemon().get("/calibrations"))["calibrations"];
  ASSERT_EQ(sets.size(), 1U);
  EXPECT_EQ(sets[0]["state"], "unreadable");
  EXPECT_EQ(body_of(daemon().get("/calibrations/" + calibration_))["state"], "unreadable");
  const httplib::Result refused = daemon().post("/sessions", R"({"name": "x"})");
  expect_error(refused, 409, "calibration_unreadable");
  EXPECT_THAT(body_of(refused)["message"].get<std::string>(),
              HasSubstr("calibration " + calibration_ + " is unreadable"));
  EXPECT_THAT(body_of(refused)["message"].get<std::string>(), Not(HasSubstr("no calibration")));
  expect_no_state_dir(refused);
  expect_no_state_dir(daemon().get("/status"));
  write_text(file, good);
  EXPECT_EQ(daemon().status()["calibration"]["state"], "complete");
}

TEST_F(RoutesDamagedRecords, NotFoundNamesTheIdButNotTheStateDirectory) {
  for (const char* path : {"/sessions/2020-01-01T000000-none", "/calibrations/2020-01-01T000000",
                           "/sessions/2020-01-01T000000-none/maps/maps.json"}) {
    const httplib::Result result = daemon().get(path);
    expect_error(result, 404, "not_found");
    EXPECT_THAT(body_of(result)["message"].get<std::string>(), HasSubstr("2020-01-01T000000"));
    expect_no_state_dir(result);
  }
  const httplib::Result deleted = daemon().del("/sessions/2020-01-01T000000-none");
  expect_error(deleted, 404, "not_found");
  expect_no_state_dir(deleted);
}

}  // namespace
}  // namespace horizon::daemon::testing
