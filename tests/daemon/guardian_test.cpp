// The lamp guardian (horizon/daemon/all_off/guardian.hpp): its watch on a
// socket pair in-process (the daemon's end closing, a stop said first, a
// parent gone with the link still open), its all-off only once the daemon is
// gone, and the real `horizond --guardian` started, released and killed.

#include "horizon/daemon/all_off/guardian.hpp"

#include <gtest/gtest.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <fstream>
#include <future>
#include <nlohmann/json.hpp>
#include <sstream>

#include "horizon/daemon/all_off/all_off.hpp"
#include "horizon/drivers/sim_rig.hpp"
#include "horizon/sim/sim_relay_bank.hpp"
#include "routes_fixtures.hpp"

namespace horizon::daemon::testing {
namespace {

using namespace std::chrono_literals;

// Generous: these prove liveness, the integration tests measure the delay.
constexpr auto kLiveness = 10s;

class Link {
 public:
  Link() {
    int ends[2];
    EXPECT_EQ(::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, ends), 0);
    daemon_ = ends[0];
    guardian_ = ends[1];
  }
  ~Link() {
    close_daemon_end();
    ::close(guardian_);
  }
  int daemon_end() const { return daemon_; }
  int guardian_end() const { return guardian_; }
  void close_daemon_end() {
    if (daemon_ >= 0) {
      ::close(daemon_);
      daemon_ = -1;
    }
  }
  void say(char byte) const { EXPECT_EQ(::send(daemon_, &byte, 1, MSG_NOSIGNAL), 1); }
  // The byte the guardian end sent, or 0 after `timeout`.
  char heard(std::chrono::milliseconds timeout) const {
    pollfd watch{daemon_, POLLIN, 0};
    char byte = 0;
    if (::poll(&watch, 1, static_cast<int>(timeout.count())) == 1) {
      EXPECT_EQ(::read(daemon_, &byte, 1), 1);
    }
    return byte;
  }

 private:
  int daemon_ = -1;
  int guardian_ = -1;
};

std::future<DaemonEnd> watch(const Link& link, const std::function<bool()>& parent_alive) {
  return std::async(std::launch::async, [&link, parent_alive] {
    return wait_for_daemon_end(link.guardian_end(), parent_alive, 20ms);
  });
}

bool alive() {
  return true;
}

TEST(GuardianWatch, EndsWhenTheDaemonsEndCloses) {
  Link link;
  std::future<DaemonEnd> end = watch(link, alive);
  EXPECT_EQ(end.wait_for(100ms), std::future_status::timeout) << "nothing happened yet";
  link.close_daemon_end();
  ASSERT_EQ(end.wait_for(kLiveness), std::future_status::ready);
  EXPECT_EQ(end.get(), DaemonEnd::Died);
}

TEST(GuardianWatch, AStopSaidBeforeTheEndIsACleanStop) {
  Link link;
  std::future<DaemonEnd> end = watch(link, alive);
  link.say('S');
  link.close_daemon_end();
  ASSERT_EQ(end.wait_for(kLiveness), std::future_status::ready);
  EXPECT_EQ(end.get(), DaemonEnd::Stopping);
}

TEST(GuardianWatch, AParentGoneWithTheLinkStillOpenIsADeath) {
  Link link;
  std::atomic<bool> parent{true};
  std::future<DaemonEnd> end = watch(link, [&parent] { return parent.load(); });
  EXPECT_EQ(end.wait_for(100ms), std::future_status::timeout);
  parent = false;  // as when a forked child of the dead daemon keeps its end
  ASSERT_EQ(end.wait_for(kLiveness), std::future_status::ready);
  EXPECT_EQ(end.get(), DaemonEnd::Died);
}

// The guardian holds no device while the daemon lives, then switches the
// board off through the all-off once the daemon's end closes.
TEST(GuardianWatch, SwitchesEveryLampOffOnlyOnceTheDaemonIsGone) {
  ScratchDir dir("horizon-guardian-test");
  const config::RigConfig rig = small_sim_rig(dir.path());
  sim::SimRelayBank(drivers::sim_relay_params(rig)).set(4, true);  // lamp S on
  Link link;
  std::atomic<int> opened{0};
  const GuardianAction all_off = [&](DaemonEnd) {
    std::ostringstream said;
    return switch_every_lamp_off(
        rig, "rig.json",
        [&] {
          ++opened;
          return std::make_unique<sim::SimRelayBank>(drivers::sim_relay_params(rig));
        },
        said, said);
  };
  std::ostringstream log;
  std::future<int> status = std::async(std::launch::async, [&] {
    return guard_until_daemon_ends(link.guardian_end(), 4242, alive, all_off, log, 20ms);
  });
  EXPECT_EQ(link.heard(kLiveness), 'A') << "the guardian says it is armed";
  EXPECT_EQ(status.wait_for(100ms), std::future_status::timeout);
  EXPECT_EQ(opened, 0) << "the relays belong to the daemon while it lives";
  EXPECT_EQ(sim::read_relay_state(dir / "relays.state")[4], true);

  link.close_daemon_end();
  ASSERT_EQ(status.wait_for(kLiveness), std::future_status::ready);
  EXPECT_EQ(status.get(), kAllOff);
  EXPECT_EQ(opened, 1);
  EXPECT_EQ(sim::read_relay_state(dir / "relays.state"), std::vector<bool>(8, false));
  EXPECT_NE(log.str().find("horizond (pid 4242) is gone; switching every lamp off"),
            std::string::npos)
      << log.str();
}

// ---- the real program -------------------------------------------------------

class RealGuardian : public ::testing::Test {
 protected:
  RealGuardian() {
    nlohmann::json rig;
    std::ifstream(std::filesystem::path(HORIZON_SOURCE_DIR) / "config" / "rig.sim.json") >> rig;
    rig["relays"]["sim"]["state_file"] = (dir_ / "relays.state").string();
    rig["state_dir"] = (dir_ / "state").string();
    std::ofstream(dir_ / "rig.json") << rig.dump(2);
    sim::SimRelayBank({8, dir_ / "relays.state", {}}).set(1, true);  // lamp NE on
  }

  std::unique_ptr<Guardian> start() const {
    return Guardian::start(HORIZOND_BINARY, {"horizond", "--guardian", "--config",
                                             (dir_ / "rig.json").string(), "--log-level", "warn"});
  }

  std::vector<bool> contacts() const { return sim::read_relay_state(dir_ / "relays.state"); }

  ScratchDir dir_{"horizon-real-guardian-test"};
};

TEST_F(RealGuardian, ReleasedItSwitchesEveryLampOffAgainAndExits) {
  const std::unique_ptr<Guardian> guardian = start();
  EXPECT_EQ(contacts()[1], true) << "an armed guardian touches nothing";
  EXPECT_EQ(guardian->release(kLiveness), kGuardianDone);
  EXPECT_EQ(contacts(), std::vector<bool>(8, false));
  EXPECT_EQ(::kill(guardian->pid(), 0), -1) << "reaped: no process is left behind";
}

TEST_F(RealGuardian, IgnoresTheSignalsThatStopTheDaemon) {
  const std::unique_ptr<Guardian> guardian = start();
  for (const int signal : {SIGTERM, SIGINT, SIGHUP, SIGQUIT}) {
    ASSERT_EQ(::kill(guardian->pid(), signal), 0);
  }
  pollfd watch{guardian->link(), POLLIN, 0};
  EXPECT_EQ(::poll(&watch, 1, 200), 0) << "the guardian died of a stop signal";
  EXPECT_EQ(guardian->release(kLiveness), kGuardianDone);
}

TEST_F(RealGuardian, ItsDeathShowsOnTheLink) {
  const std::unique_ptr<Guardian> guardian = start();
  ASSERT_EQ(::kill(guardian->pid(), SIGKILL), 0);
  pollfd watch{guardian->link(), POLLIN, 0};
  ASSERT_EQ(::poll(&watch, 1, static_cast<int>(std::chrono::milliseconds(kLiveness).count())), 1);
  char byte = 0;
  EXPECT_EQ(::read(guardian->link(), &byte, 1), 0) << "end of file";
  EXPECT_EQ(guardian->reap(), "was killed by signal 9 (Killed)");
  EXPECT_EQ(guardian->release(kLiveness), "was killed by signal 9 (Killed)");
}

TEST_F(RealGuardian, AProgramThatNeverArmsIsRefused) {
  try {
    Guardian::start("/bin/true", {"true"});
    FAIL() << "started a guardian that never armed";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("did not start: it exited with status 0"),
              std::string::npos)
        << error.what();
  }
}

}  // namespace
}  // namespace horizon::daemon::testing
