// horizond assembled in-process: what it tells the service manager and when,
// the lamps at stop, and the --listen parser.

#include <gtest/gtest.h>

#include <thread>

#include "horizon/daemon/sequencer.hpp"
#include "horizon/sim/sim_relay_bank.hpp"
#include "routes_fixtures.hpp"

namespace horizon::daemon::testing {
namespace {

using namespace std::chrono_literals;

TEST(DaemonApp, ReadyComesFirstAndStoppingAfterTheLampsAreOff) {
  auto notifier = std::make_shared<RecordingNotifier>(std::chrono::microseconds(100000));
  DaemonOptions options;
  options.notifier = notifier;
  auto daemon = std::make_unique<DaemonUnderTest>(DaemonUnderTest::RigChange{}, options);
  const std::filesystem::path relays = daemon->dir() / "relays.state";
  std::this_thread::sleep_for(200ms);  // idle: a few 50 ms heartbeats
  const std::string id = body_of(daemon->post("/calibrations"))["id"];
  ASSERT_NE(daemon->wait_for_prompt(id), 0U);
  ASSERT_EQ(daemon->post("/continue")->status, 200);
  // Let a lamp come on, then stop as SIGTERM would.
  const auto deadline = std::chrono::steady_clock::now() + 30s;
  while (daemon->status()["sequencer"]["state"] != "capturing" &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(2ms);
  }
  daemon->daemon().stop();
  EXPECT_EQ(sim::read_relay_state(relays), std::vector<bool>(8, false));
  EXPECT_FALSE(daemon->daemon().sequencer().status().job.has_value());

  const std::vector<std::string> messages = notifier->messages();
  ASSERT_FALSE(messages.empty());
  EXPECT_EQ(messages.front(), "READY=1");
  const auto stopping = std::find(messages.begin(), messages.end(), "STOPPING=1");
  ASSERT_NE(stopping, messages.end());
  EXPECT_GE(std::count(messages.begin(), stopping, "WATCHDOG=1"), 2);
  EXPECT_NE(std::find(messages.begin(), stopping, "STATUS=idle"), stopping);
  EXPECT_TRUE(std::any_of(messages.begin(), stopping, [](const std::string& m) {
    return m.rfind("STATUS=capturing calibration", 0) == 0;
  }));
  daemon.reset();  // a second stop (the destructor's) is harmless
}

TEST(DaemonApp, ListenAddressesParse) {
  EXPECT_EQ(parse_listen("127.0.0.1:8470"), std::make_pair(std::string("127.0.0.1"), 8470));
  EXPECT_EQ(parse_listen("[::1]:0"), std::make_pair(std::string("::1"), 0));
  EXPECT_EQ(parse_listen("localhost:9000"), std::make_pair(std::string("localhost"), 9000));
  for (const char* bad : {"127.0.0.1", ":8470", "127.0.0.1:", "127.0.0.1:http", "1.2.3.4:70000"}) {
    EXPECT_THROW(parse_listen(bad), std::invalid_argument) << bad;
  }
}

TEST(DaemonApp, ASecondDaemonOnTheSameStateDirectoryStopsBeforeTouchingTheLamps) {
  DaemonUnderTest first;
  const std::size_t switches = first.daemon().sim()->relays->log().size();
  config::RigConfig rig = small_sim_rig(first.dir());
  DaemonOptions options;
  options.source = "second.json";
  try {
    Daemon second(rig, options);
    FAIL() << "two daemons on one state directory";
  } catch (const StartupFailure& failure) {
    EXPECT_NE(std::string(failure.what()).find("second.json: state_dir"), std::string::npos)
        << failure.what();
  }
  // The first daemon's board saw no switch from the second.
  EXPECT_EQ(first.daemon().sim()->relays->log().size(), switches);
}

}  // namespace
}  // namespace horizon::daemon::testing
