// horizon calibrate / capture / resume against a fake horizond: the requests
// in order, prompts answered (--yes, Enter), Ctrl-C cancelling, a failed job's
// message and exit status, a refused start, a dropped event stream.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <sstream>
#include <thread>

#include "client_fake_daemon.hpp"
#include "horizon/client/job.hpp"

namespace horizon::client {
namespace {

using fakes::FakeDaemon;
using nlohmann::json;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

// A terminal whose operator does one thing each time the client waits.
class ScriptedConsole final : public OperatorConsole {
 public:
  std::function<Answer()> answer = [] { return Answer::Nothing; };
  int waits = 0;
  Answer wait(std::chrono::milliseconds timeout) override {
    ++waits;
    const Answer given = answer();
    if (given == Answer::Nothing)
      std::this_thread::sleep_for(std::min(timeout, std::chrono::milliseconds(5)));
    return given;
  }
};

struct JobRun {
  int status = -1;
  std::string out;
  std::string errors;
  std::string display;
};

JobRun run(FakeDaemon& daemon, JobRequest request, bool yes, OperatorConsole& console,
           const std::atomic<bool>& interrupted, std::string token = "") {
  DaemonClient client(Endpoint{daemon.url(), std::move(token)});
  JobOptions options;
  options.assume_yes = yes;
  options.stream_timeout = std::chrono::seconds(5);
  std::ostringstream out, errors, shown;
  PlainDisplay display(shown);
  JobRun result;
  result.status = run_job(client, request, options, display, console, out, errors, interrupted);
  result.out = out.str();
  result.errors = errors.str();
  result.display = shown.str();
  return result;
}

JobRequest capture(const std::string& name) {
  return {JobKind::Capture, name, ""};
}

TEST(ClientJob, CaptureWithYesStartsFollowsAnswersAndReportsWhereTheMapsAre) {
  FakeDaemon daemon;
  ScriptedConsole console;
  std::atomic<bool> interrupted{false};
  const JobRun result = run(daemon, capture("small-objects"), true, console, interrupted);

  EXPECT_EQ(result.status, kJobComplete) << result.errors;
  // The stream is open before the job starts, so its first prompt cannot be missed.
  EXPECT_THAT(daemon.request_lines(),
              ElementsAre("GET /status", "GET /events", "POST /sessions", "POST /continue",
                          "GET /sessions/" + daemon.job_id));
  const auto requests = daemon.requests();
  EXPECT_EQ(json::parse(requests[2].body), (json{{"name", "small-objects"}}));
  EXPECT_EQ(json::parse(requests[3].body), (json{{"prompt_id", 7}}));
  EXPECT_EQ(console.waits, 0) << "--yes must not wait for the terminal";
  EXPECT_THAT(result.display, HasSubstr("Place the target."));
  EXPECT_THAT(result.display, HasSubstr("target under lamp N (1/9 images)"));
  EXPECT_THAT(result.display, HasSubstr("pipeline: shadows"));
  EXPECT_THAT(result.out, HasSubstr("session " + daemon.job_id + " complete"));
  EXPECT_THAT(result.out, HasSubstr(daemon.url() + "/sessions/" + daemon.job_id + "/preview.png"));
}

TEST(ClientJob, CalibrationAndResumeUseTheirRoutes) {
  FakeDaemon daemon;
  ScriptedConsole console;
  std::atomic<bool> interrupted{false};
  EXPECT_EQ(run(daemon, {JobKind::Calibration, "", ""}, true, console, interrupted).status,
            kJobComplete);
  const JobRun resumed =
      run(daemon, {JobKind::Resume, "", daemon.job_id}, true, console, interrupted);
  EXPECT_EQ(resumed.status, kJobComplete) << resumed.errors;
  const auto lines = daemon.request_lines();
  const auto requests = daemon.requests();
  EXPECT_EQ(lines[2], "POST /calibrations");
  EXPECT_EQ(requests[2].body, "{}") << "no name: an empty JSON object, with its length";
  EXPECT_NE(std::find(lines.begin(), lines.end(), "POST /sessions/" + daemon.job_id + "/resume"),
            lines.end());
}

TEST(ClientJob, EnterAtTheTerminalAnswersThePromptById) {
  FakeDaemon daemon;
  ScriptedConsole console;
  console.answer = [] { return OperatorConsole::Answer::Continue; };
  std::atomic<bool> interrupted{false};
  const JobRun result = run(daemon, capture(""), false, console, interrupted);
  EXPECT_EQ(result.status, kJobComplete) << result.errors;
  EXPECT_EQ(console.waits, 1);
  EXPECT_THAT(result.display, HasSubstr("press Enter"));
  const auto requests = daemon.requests();
  ASSERT_GE(requests.size(), 4u);
  EXPECT_EQ(requests[3].target, "/continue");
  EXPECT_EQ(json::parse(requests[3].body), (json{{"prompt_id", 7}}));
}

TEST(ClientJob, AFailedJobExitsNonZeroWithTheDaemonsMessage) {
  FakeDaemon daemon;
  daemon.on_continue = [](FakeDaemon& fake, const httplib::Request&, httplib::Response& reply) {
    const std::string why =
        "lamp NE (relay channel 1) did not light: the image is no brighter "
        "than the dark frame; check the bulb and its fuse";
    fake.publish("fault", {{"code", "lamp_not_lighting"}, {"message", why}, {"lamp", "NE"}});
    fakes::publish_job_done(fake, "failed", {{"code", "lamp_not_lighting"}, {"message", why}});
    reply.set_content("{}", "application/json");
  };
  ScriptedConsole console;
  std::atomic<bool> interrupted{false};
  const JobRun result = run(daemon, capture("small-objects"), true, console, interrupted);
  EXPECT_EQ(result.status, kJobFailed);
  EXPECT_THAT(result.errors, HasSubstr("capture " + daemon.job_id +
                                       " failed: lamp NE (relay "
                                       "channel 1) did not light"));
  EXPECT_THAT(result.errors, HasSubstr("(lamp_not_lighting)"));
  EXPECT_EQ(result.out, "") << "nothing claims a complete session";
}

TEST(ClientJob, ARefusedStartPrintsTheDaemonsMessage) {
  FakeDaemon daemon;
  daemon.on_start = [](FakeDaemon&, const httplib::Request&, httplib::Response& reply) {
    FakeDaemon::reply_error(reply, 409, "no_calibration",
                            "no calibration yet: run `horizon calibrate` first");
  };
  ScriptedConsole console;
  std::atomic<bool> interrupted{false};
  const JobRun result = run(daemon, capture(""), true, console, interrupted);
  EXPECT_EQ(result.status, kJobFailed);
  EXPECT_EQ(result.errors, "horizon: no calibration yet: run `horizon calibrate` first\n");
}

TEST(ClientJob, CtrlCAtAPromptCancelsTheJobAndExitsNonZero) {
  FakeDaemon daemon;
  std::atomic<bool> interrupted{false};
  ScriptedConsole console;
  // The operator presses Ctrl-C instead of Enter.
  console.answer = [&] {
    interrupted = true;
    return OperatorConsole::Answer::Nothing;
  };
  const JobRun result = run(daemon, capture(""), false, console, interrupted);
  EXPECT_EQ(result.status, kJobInterrupted);
  EXPECT_THAT(daemon.request_lines(),
              ElementsAre("GET /status", "GET /events", "POST /sessions", "POST /cancel"));
  EXPECT_THAT(result.errors, HasSubstr("cancelling capture " + daemon.job_id));
  EXPECT_THAT(result.errors, HasSubstr("horizon resume " + daemon.job_id));
}

TEST(ClientJob, TheTokenGoesWithEveryRequest) {
  FakeDaemon daemon;
  ScriptedConsole console;
  std::atomic<bool> interrupted{false};
  ASSERT_EQ(run(daemon, capture(""), true, console, interrupted, "s3cret").status, kJobComplete);
  for (const auto& request : daemon.requests()) {
    EXPECT_EQ(request.authorization, "Bearer s3cret") << request.method << " " << request.target;
  }
}

TEST(ClientJob, ADroppedStreamIsReopenedAfterTheLastEventSeen) {
  FakeDaemon daemon;
  daemon.status = {{"sequencer", {{"state", "capturing"}, {"id", daemon.job_id}}}};
  daemon.on_continue = [](FakeDaemon& fake, const httplib::Request&, httplib::Response& reply) {
    fakes::publish_progress(fake, "dark frame", 0.1);
    fake.drop_streams();
    fakes::publish_progress(fake, "target under lamp N", 0.2);
    fakes::publish_job_done(fake, "complete");
    reply.set_content("{}", "application/json");
  };
  ScriptedConsole console;
  std::atomic<bool> interrupted{false};
  const JobRun result = run(daemon, capture(""), true, console, interrupted);
  EXPECT_EQ(result.status, kJobComplete) << result.errors;
  const auto lines = daemon.request_lines();
  const auto reopened = std::find_if(lines.begin(), lines.end(), [](const std::string& line) {
    return line.rfind("GET /events?after=", 0) == 0;
  });
  ASSERT_NE(reopened, lines.end());
  EXPECT_THAT(result.display, HasSubstr("target under lamp N"));
}

TEST(ClientJob, ADaemonThatRestartedMidJobIsNoticedThroughItsStatus) {
  FakeDaemon daemon;
  daemon.on_continue = [](FakeDaemon& fake, const httplib::Request&, httplib::Response& reply) {
    fakes::publish_progress(fake, "target under lamp N", 0.2);
    // kill -9 and a restart: the job's events end, its session is interrupted.
    fake.set_status({{"sequencer",
                      {{"state", "idle"},
                       {"id", ""},
                       {"last_job",
                        {{"job", "capture"},
                         {"id", fake.job_id},
                         {"state", "interrupted"},
                         {"failure", nullptr}}}}}});
    fake.drop_streams();
    reply.set_content("{}", "application/json");
  };
  ScriptedConsole console;
  std::atomic<bool> interrupted{false};
  const JobRun result = run(daemon, capture(""), true, console, interrupted);
  EXPECT_EQ(result.status, kJobFailed);
  EXPECT_THAT(result.errors, HasSubstr("capture " + daemon.job_id + " was interrupted"));
  EXPECT_THAT(result.errors, HasSubstr("horizon resume " + daemon.job_id));
}

TEST(ClientJob, ADaemonThatStopsMidJobIsReportedWithHowToResume) {
  auto daemon = std::make_unique<FakeDaemon>();
  const std::string job_id = daemon->job_id;
  std::atomic<bool> stop_daemon{false};
  daemon->on_continue = [&](FakeDaemon& fake, const httplib::Request&, httplib::Response& reply) {
    fakes::publish_progress(fake, "target under lamp N", 0.2);
    stop_daemon = true;
    reply.set_content("{}", "application/json");
  };
  // The daemon goes away (SIGTERM, a crash) once the capture is under way.
  std::thread stopper([&] {
    while (!stop_daemon)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    daemon.reset();
  });
  ScriptedConsole console;
  std::atomic<bool> interrupted{false};
  DaemonClient client(Endpoint{daemon->url(), ""});
  std::ostringstream out, errors, shown;
  PlainDisplay display(shown);
  JobOptions options;
  options.assume_yes = true;
  options.reconnect_for = std::chrono::milliseconds(500);
  const int status =
      run_job(client, capture(""), options, display, console, out, errors, interrupted);
  stopper.join();
  EXPECT_EQ(status, kJobFailed);
  EXPECT_THAT(errors.str(), HasSubstr("stopped while the job ran"));
  EXPECT_THAT(errors.str(), HasSubstr("`horizon resume " + job_id + "`"));
}

TEST(ClientJob, AStatusThatNamesTheLastEventStartsTheStreamThere) {
  FakeDaemon daemon;
  daemon.publish("warning", {{"message", "an old warning the client must not show"}});
  daemon.status = {{"state", "idle"}, {"last_event", 1}};
  ScriptedConsole console;
  std::atomic<bool> interrupted{false};
  const JobRun result = run(daemon, capture(""), true, console, interrupted);
  EXPECT_EQ(result.status, kJobComplete) << result.errors;
  EXPECT_EQ(daemon.request_lines()[1], "GET /events?after=1");
  EXPECT_THAT(result.display, ::testing::Not(HasSubstr("old warning")));
}

}  // namespace
}  // namespace horizon::client
