// Calibrations and sessions through the API: a whole calibration and capture
// answered through /continue, the records they leave, the maps, preview and
// relight of the session, and the refusals of a busy or idle sequencer.

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <thread>

#include "routes_fixtures.hpp"

namespace horizon::daemon::testing {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;

cv::Mat png_of(const httplib::Result& result) {
  EXPECT_EQ(result->get_header_value("Content-Type"), "image/png");
  const std::vector<unsigned char> bytes(result->body.begin(), result->body.end());
  return cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
}

// One daemon, calibrated and with one complete session, for the tests that
// only read.
class RoutesCaptured : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    daemon_ = new DaemonUnderTest();
    calibration_ = daemon_->calibrate();
    session_ = daemon_->capture("small-objects");
  }
  static void TearDownTestSuite() {
    delete daemon_;
    daemon_ = nullptr;
  }
  static DaemonUnderTest& daemon() { return *daemon_; }
  static const std::string& calibration() { return calibration_; }
  static const std::string& session() { return session_; }
  static std::string session_path(const std::string& rest) {
    return "/sessions/" + session_ + rest;
  }

 private:
  static DaemonUnderTest* daemon_;
  static std::string calibration_;
  static std::string session_;
};

DaemonUnderTest* RoutesCaptured::daemon_ = nullptr;
std::string RoutesCaptured::calibration_;
std::string RoutesCaptured::session_;

TEST_F(RoutesCaptured, TheCalibrationIsListedCurrentAndInTheStatus) {
  const json sets = body_of(daemon().get("/calibrations"))["calibrations"];
  ASSERT_EQ(sets.size(), 1U);
  EXPECT_EQ(sets[0]["id"], calibration());
  EXPECT_EQ(sets[0]["state"], "complete");
  EXPECT_EQ(sets[0]["current"], true);
  const json set = body_of(daemon().get("/calibrations/" + calibration()));
  EXPECT_EQ(set["frame_size"], json({320, 240}));
  EXPECT_EQ(set["white"].size(), 8U);
  EXPECT_TRUE(set["failure"].is_null());
  const json status = daemon().status();
  EXPECT_EQ(status["calibration"]["id"], calibration());
  EXPECT_GE(status["calibration"]["age_s"].get<long long>(), 0);
  EXPECT_TRUE(status["calibration"]["warning"].is_null());
  EXPECT_EQ(status["sequencer"]["last_job"]["id"], session());
}

TEST_F(RoutesCaptured, TheSessionIsCompleteWithItsManifest) {
  const json sessions = body_of(daemon().get("/sessions"))["sessions"];
  ASSERT_EQ(sessions.size(), 1U);
  EXPECT_EQ(sessions[0]["id"], session());
  const json one = body_of(daemon().get(session_path("")));
  EXPECT_EQ(one["state"], "complete");
  EXPECT_EQ(one["calibration_id"], calibration());
  EXPECT_EQ(one["manifest"]["format"], "horizon-session/1");
  EXPECT_EQ(one["manifest"]["images"]["target"].size(), 8U);
  EXPECT_EQ(one["maps"], true);
  EXPECT_EQ(one["preview"], true);
}

TEST_F(RoutesCaptured, TheLampsWereCountedAndAreOff) {
  const json lamps = daemon().status()["lamps"];
  for (const json& lamp : lamps) {
    EXPECT_EQ(lamp["on"], false) << lamp.dump();
    // White reference, the target, and N again for the checkerboard.
    EXPECT_GE(lamp["switch_ons"].get<int>(), 2) << lamp.dump();
    EXPECT_GT(lamp["on_hours"].get<double>(), 0.0) << lamp.dump();
  }
}

TEST_F(RoutesCaptured, MapsFilesAreServedAndOnlyThose) {
  const httplib::Result maps = daemon().get(session_path("/maps/maps.json"));
  ASSERT_EQ(maps->status, 200);
  EXPECT_EQ(body_of(maps)["format"], "horizon-maps/1");
  const cv::Mat north = png_of(daemon().get(session_path("/maps/horizon/N.png")));
  EXPECT_EQ(north.size(), cv::Size(320, 240));
  EXPECT_EQ(north.depth(), CV_16U);
  expect_error(daemon().get(session_path("/maps/horizon/X.png")), 404, "not_found");
  expect_error(daemon().get(session_path("/maps/..%2Fsession.json")), 400, "invalid_argument");
  expect_error(daemon().get(session_path("/maps/horizon/../../session.json")), 400,
               "invalid_argument");
}

TEST_F(RoutesCaptured, ThePreviewIsASixteenBitPng) {
  const cv::Mat preview = png_of(daemon().get(session_path("/preview.png")));
  EXPECT_EQ(preview.size(), cv::Size(320, 240));
  EXPECT_EQ(preview.type(), CV_16UC1);
  EXPECT_GT(cv::countNonZero(preview), 0);
}

TEST_F(RoutesCaptured, RelightRendersAnyLightAndRefusesImpossibleOnes) {
  const cv::Mat low = png_of(daemon().get(session_path("/relight?azimuth=90&elevation=10")));
  const cv::Mat high = png_of(daemon().get(session_path("/relight?azimuth=90&elevation=80")));
  ASSERT_EQ(low.type(), CV_16UC1);
  EXPECT_EQ(low.size(), cv::Size(320, 240));
  // A grazing light leaves more of the surface in cast shadow than one overhead.
  EXPECT_LT(cv::mean(low)[0], cv::mean(high)[0]);
  for (const std::string query :
       {"?azimuth=90&elevation=95", "?azimuth=90&elevation=0", "?azimuth=90&elevation=-5",
        "?azimuth=360&elevation=30", "?azimuth=abc&elevation=30", "?elevation=30", "?azimuth=10",
        "?azimuth=10&elevation=30x"}) {
    SCOPED_TRACE(query);
    expect_error(daemon().get(session_path("/relight" + query)), 400, "invalid_argument");
  }
}

TEST_F(RoutesCaptured, TheEventStreamReplaysTheJobsFromTheStart) {
  std::string received;
  auto client = daemon().client();
  client->Get("/events?after=0", [&](const char* data, std::size_t length) {
    received.append(data, length);
    return received.find("event: job_done") == std::string::npos ||
           received.rfind("event: job_done") == received.find("event: job_done");
  });
  EXPECT_EQ(received.rfind("id: 1\n", 0), 0U) << received.substr(0, 200);
  EXPECT_NE(received.find("event: prompt\n"), std::string::npos);
  EXPECT_NE(received.find("event: progress\n"), std::string::npos);
  EXPECT_NE(received.find("\"kind\":\"place_white_reference\""), std::string::npos);
  EXPECT_NE(received.find("event: job_done\n"), std::string::npos);
}

// A browser's EventSource reconnects to the URL it first opened, with the id
// of the last event it got in Last-Event-ID: the stream resumes after that
// one rather than replaying the history again.
TEST_F(RoutesCaptured, AReconnectingEventSourceResumesAfterItsLastEventId) {
  std::string received;
  auto client = daemon().client();
  const httplib::Headers resume{{"Last-Event-ID", "3"}};
  client->Get("/events?after=0", resume, [&](const char* data, std::size_t length) {
    received.append(data, length);
    return received.find("\n\n") == std::string::npos;  // the first event is enough
  });
  EXPECT_EQ(received.rfind("id: 4\n", 0), 0U) << received.substr(0, 200);

  const httplib::Headers bad{{"Last-Event-ID", "three"}};
  const httplib::Result refused = client->Get("/events", bad);
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->status, 400);
  EXPECT_NE(refused->body.find("Last-Event-ID"), std::string::npos) << refused->body;
}

TEST_F(RoutesCaptured, AnIdleStreamSendsKeepAliveComments) {
  std::string received;
  auto client = daemon().client();
  // The fixture's keep-alive is 200 ms; nothing happens on an idle daemon.
  client->Get("/events", [&](const char* data, std::size_t length) {
    received.append(data, length);
    return received.find(": keep-alive") == std::string::npos;
  });
  EXPECT_EQ(received.rfind(": keep-alive\n\n", 0), 0U) << received;
  expect_error(daemon().get("/events?after=-1"), 400, "invalid_argument");
}

TEST_F(RoutesCaptured, ASessionThatIsNotRunningHasNoPromptAndCannotBeCancelled) {
  expect_error(daemon().post(session_path("/continue")), 409, "no_prompt");
  expect_error(daemon().post(session_path("/cancel")), 409, "wrong_state");
  expect_error(daemon().post(session_path("/resume")), 409, "not_resumable");
}

// ---- jobs of their own ------------------------------------------------------

TEST(RoutesJobs, ASecondStartIsBusyAndACancelledSessionResumesAndDeletes) {
  DaemonUnderTest daemon;
  daemon.calibrate();
  const httplib::Result started = daemon.post("/sessions", R"({"name": "grooves"})");
  ASSERT_EQ(started->status, 202) << started->body;
  const std::string id = body_of(started)["id"];
  ASSERT_NE(daemon.wait_for_prompt(id), 0U);
  expect_error(daemon.post("/sessions", "{}"), 409, "busy");
  expect_error(daemon.post("/calibrations", "{}"), 409, "busy");
  expect_error(daemon.del("/sessions/" + id), 409, "wrong_state");

  const httplib::Result cancelled = daemon.post("/sessions/" + id + "/cancel");
  ASSERT_EQ(cancelled->status, 200) << cancelled->body;
  EXPECT_EQ(daemon.finish_job(id), "interrupted");
  EXPECT_EQ(body_of(daemon.get("/sessions/" + id))["state"], "interrupted");
  expect_error(daemon.get("/sessions/" + id + "/relight?azimuth=0&elevation=30"), 404, "not_found");
  expect_error(daemon.get("/sessions/" + id + "/preview.png"), 404, "not_found");

  const httplib::Result resumed = daemon.post("/sessions/" + id + "/resume");
  ASSERT_EQ(resumed->status, 202) << resumed->body;
  EXPECT_EQ(body_of(resumed)["id"], id);
  // The session's own continue route answers its prompt.
  ASSERT_NE(daemon.wait_for_prompt(id), 0U);
  const httplib::Result answered = daemon.post("/sessions/" + id + "/continue");
  ASSERT_EQ(answered->status, 200) << answered->body;
  EXPECT_EQ(daemon.finish_job(id), "complete");
  EXPECT_EQ(body_of(daemon.get("/sessions/" + id))["state"], "complete");

  const httplib::Result deleted = daemon.del("/sessions/" + id);
  ASSERT_EQ(deleted->status, 200) << deleted->body;
  expect_error(daemon.get("/sessions/" + id), 404, "not_found");
}

TEST(RoutesJobs, AStalePromptIdIsRefused) {
  DaemonUnderTest daemon;
  const httplib::Result started = daemon.post("/calibrations", "{}");
  ASSERT_EQ(started->status, 202);
  const std::string id = body_of(started)["id"];
  const std::uint64_t prompt = daemon.wait_for_prompt(id);
  ASSERT_NE(prompt, 0U);
  expect_error(daemon.post("/continue", json{{"prompt_id", prompt + 1}}.dump()), 409, "no_prompt");
  EXPECT_EQ(daemon.post("/continue", json{{"prompt_id", prompt}}.dump())->status, 200);
  EXPECT_EQ(daemon.post("/cancel")->status, 200);
  EXPECT_EQ(daemon.finish_job(id), "failed");
  const json set = body_of(daemon.get("/calibrations"))["calibrations"][0];
  EXPECT_EQ(set["failure"]["code"], "cancelled");
}

}  // namespace
}  // namespace horizon::daemon::testing
