// Issue 14: "a lamp goes off within 1 s of the daemon dying by any cause,
// with or without systemd". The real horizond on the sim bench, no service
// manager: lamp N is lit by a calibration, then horizond dies of SIGKILL,
// SIGABRT or SIGSEGV, or a stand-in daemon dies of std::terminate, and the sim
// board's state file (its contacts, as a real board keeps them) must read all
// off within 1 s. A clean stop leaves no guardian behind, and a guardian
// killed under a running horizond locks the lamps out.
//
// Each death is measured HORIZON_GUARDIAN_RUNS times (default 2, for CI's
// budget; 20 for the figures of docs/systemd.md) and the median and maximum
// printed.

#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <thread>

#include "bench_daemon.hpp"
#include "bench_jobs.hpp"

extern char** environ;

namespace horizon::integration {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

constexpr int kChannelN = 0;  // config/rig.sim.json: lamp N on relay channel 0
constexpr int kChannelS = 4;
constexpr double kPromiseMs = 1000.0;  // the bound: 1 s

int runs() {
  const char* text = std::getenv("HORIZON_GUARDIAN_RUNS");
  const int wanted = text == nullptr ? 2 : std::atoi(text);
  return std::max(wanted, 1);
}

// The settle time keeps each lamp on 400 ms: time enough to see it on and
// kill while it is (under the sanitizers too), short enough for many runs.
RigOptions lamp_rig() {
  RigOptions options;
  options.settle_ms = 400;
  return options;
}

// A core dump is written before the kernel closes the dying process's files,
// so it would delay the guardian by its writing time (docs/systemd.md) and
// leave a large file behind: these deaths dump nothing.
void no_core_dumps() {
  const rlimit none{0, 0};
  ASSERT_EQ(::setrlimit(RLIMIT_CORE, &none), 0);
}

bool all_off(const fs::path& state_file) {
  const std::vector<bool> contacts = relay_state(state_file);
  return contacts.size() == 8 &&
         std::none_of(contacts.begin(), contacts.end(), [](bool on) { return on; });
}

// Milliseconds from `since` until every relay reads off (the state file read
// every millisecond); nothing when `timeout` passes first.
std::optional<double> ms_until_all_off(const fs::path& state_file, Clock::time_point since,
                                       std::chrono::milliseconds timeout = 10s) {
  while (!all_off(state_file)) {
    if (Clock::now() - since > timeout) {
      return std::nullopt;
    }
    std::this_thread::sleep_for(1ms);
  }
  return std::chrono::duration<double, std::milli>(Clock::now() - since).count();
}

std::optional<double> ms_until_ended(pid_t pid, Clock::time_point since) {
  if (!wait_process_ended(pid, 10s)) {
    return std::nullopt;
  }
  return std::chrono::duration<double, std::milli>(Clock::now() - since).count();
}

// A calibration on the started bench, answered until lamp N reads on.
std::string light_lamp_n(BenchDaemon& bench) {
  const std::size_t from = bench.events().mark();
  const std::string id = start_calibration(bench.api(), "guardian");
  std::size_t cursor = from;
  if (answer_next_prompt(bench.api(), bench.events(), cursor) != "place_white_reference" ||
      !wait_relay_on(bench.rig().relay_state, kChannelN, 30s)) {
    throw std::runtime_error("lamp N did not go on; events:\n" + bench.events().describe());
  }
  return id;
}

struct Figures {
  std::vector<double> ms;
  void add(double value) { ms.push_back(value); }
  std::string describe() const {
    std::vector<double> sorted = ms;
    std::sort(sorted.begin(), sorted.end());
    const std::size_t half = sorted.size() / 2;
    const double median =
        sorted.size() % 2 == 1 ? sorted[half] : (sorted[half - 1] + sorted[half]) / 2.0;
    std::ostringstream text;
    text.precision(1);
    text << std::fixed << "median " << median << " ms, max " << sorted.back() << " ms over "
         << sorted.size() << " runs";
    return text.str();
  }
};

void report(const std::string& what, const Figures& off, const Figures& gone) {
  const std::string line =
      what + ": every relay off " + off.describe() + "; guardian ended " + gone.describe();
  std::cout << "[ figures  ] " << line << std::endl;
  ::testing::Test::RecordProperty("figures", line);
}

// horizond killed by `signal` with lamp N on, `runs()` times.
void lamp_off_after_death_by(int signal, const std::string& what) {
  no_core_dumps();
  BenchDaemon bench(lamp_rig());
  Figures off;
  Figures gone;
  for (int run = 0; run < runs(); ++run) {
    bench.start();
    light_lamp_n(bench);
    const pid_t daemon = bench.daemon().pid();
    const pid_t guardian = bench.daemon().guardian_pid();
    ASSERT_GT(guardian, 0) << "horizond has no lamp guardian";
    const Clock::time_point killed = Clock::now();
    ASSERT_EQ(::kill(daemon, signal), 0);
    const std::optional<double> off_ms = ms_until_all_off(bench.rig().relay_state, killed);
    const std::optional<double> gone_ms = ms_until_ended(guardian, killed);
    EXPECT_EQ(bench.kill_with(signal), -signal) << "horizond did not die of " << what;
    ASSERT_TRUE(off_ms) << "a lamp stayed on 10 s after " << what << ":\n"
                        << bench.daemon().output();
    ASSERT_TRUE(gone_ms) << "the guardian did not end";
    EXPECT_LE(*off_ms, kPromiseMs) << what << ", run " << run;
    off.add(*off_ms);
    gone.add(*gone_ms);
    EXPECT_NE(
        bench.daemon().output().find("horizond guardian: horizond (pid " + std::to_string(daemon) +
                                     ") is gone; switching every lamp off"),
        std::string::npos)
        << bench.daemon().output();
  }
  report(what + " during a lamp", off, gone);
}

TEST(Guardian, ALampGoesOffWithinASecondOfKillNine) {
  run_or_fail([] { lamp_off_after_death_by(SIGKILL, "kill -9"); });
}

TEST(Guardian, ALampGoesOffWithinASecondOfAnAbort) {
  run_or_fail([] { lamp_off_after_death_by(SIGABRT, "kill -ABRT"); });
}

// In the sanitizer build ASan takes SIGSEGV itself, writes its report and
// exits 1, which takes hundreds of milliseconds; horizond as installed has no
// such handler, so here too the kernel's default action kills it.
class KernelTakesSegfaults {
 public:
  KernelTakesSegfaults() {
    const char* options = std::getenv("ASAN_OPTIONS");
    if (options != nullptr) {
      saved_ = options;
    }
    ::setenv("ASAN_OPTIONS",
             (saved_ ? *saved_ + ":" : std::string()).append("handle_segv=0").c_str(), 1);
  }
  ~KernelTakesSegfaults() {
    if (saved_) {
      ::setenv("ASAN_OPTIONS", saved_->c_str(), 1);
    } else {
      ::unsetenv("ASAN_OPTIONS");
    }
  }
  KernelTakesSegfaults(const KernelTakesSegfaults&) = delete;
  KernelTakesSegfaults& operator=(const KernelTakesSegfaults&) = delete;

 private:
  std::optional<std::string> saved_;
};

TEST(Guardian, ALampGoesOffWithinASecondOfASegfault) {
  const KernelTakesSegfaults kernel;
  run_or_fail([] { lamp_off_after_death_by(SIGSEGV, "kill -SEGV"); });
}

// std::terminate in a stand-in daemon (tests/support/guardian_host.cpp):
// horizond has no way to throw what nobody catches on purpose.
TEST(Guardian, ALampGoesOffWithinASecondOfAnUncaughtException) {
  run_or_fail([] {
    no_core_dumps();
    const ScratchDir dir("horizon-it-guardian-host");
    const RigFiles rig = write_rig(dir.path(), lamp_rig());
    Figures off;
    Figures gone;
    for (int run = 0; run < runs(); ++run) {
      int trigger[2];
      ASSERT_EQ(::pipe(trigger), 0);
      posix_spawn_file_actions_t actions;
      posix_spawn_file_actions_init(&actions);
      posix_spawn_file_actions_adddup2(&actions, trigger[0], STDIN_FILENO);
      posix_spawn_file_actions_addclose(&actions, trigger[1]);
      const std::string log = (dir.path() / "host.log").string();
      posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(),
                                       O_WRONLY | O_CREAT | O_APPEND, 0644);
      posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
      std::vector<std::string> argv{HORIZON_GUARDIAN_HOST, horizond_binary().string(),
                                    rig.config.string(), rig.relay_state.string()};
      std::vector<char*> args;
      for (std::string& arg : argv) {
        args.push_back(arg.data());
      }
      args.push_back(nullptr);
      pid_t host = -1;
      ASSERT_EQ(::posix_spawn(&host, args[0], &actions, nullptr, args.data(), environ), 0);
      posix_spawn_file_actions_destroy(&actions);
      ::close(trigger[0]);
      ASSERT_TRUE(wait_relay_on(rig.relay_state, kChannelS, 30s));
      const std::vector<pid_t> children = child_processes(host);
      ASSERT_EQ(children.size(), 1U) << "the host has no guardian";
      const Clock::time_point thrown = Clock::now();
      ASSERT_EQ(::write(trigger[1], "\n", 1), 1);
      const std::optional<double> off_ms = ms_until_all_off(rig.relay_state, thrown);
      const std::optional<double> gone_ms = ms_until_ended(children.front(), thrown);
      int status = 0;
      ::waitpid(host, &status, 0);
      ::close(trigger[1]);
      std::ifstream in(log);
      const std::string output((std::istreambuf_iterator<char>(in)),
                               std::istreambuf_iterator<char>());
      EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGABRT) << output;
      EXPECT_NE(output.find("terminate called after throwing"), std::string::npos) << output;
      ASSERT_TRUE(off_ms) << "lamp S stayed on:\n" << output;
      ASSERT_TRUE(gone_ms);
      EXPECT_LE(*off_ms, kPromiseMs);
      off.add(*off_ms);
      gone.add(*gone_ms);
    }
    report("std::terminate (uncaught exception) during a lamp", off, gone);
  });
}

// SIGTERM during a lamp: horizond switches it off itself, its guardian
// switches everything off again, and horizond waits for it: no guardian
// outlives the daemon.
TEST(Guardian, ACleanStopLeavesNoGuardianBehind) {
  run_or_fail([] {
    BenchDaemon bench(lamp_rig());
    Figures stopped;
    Figures unused;
    for (int run = 0; run < runs(); ++run) {
      bench.start();
      light_lamp_n(bench);
      const pid_t guardian = bench.daemon().guardian_pid();
      ASSERT_GT(guardian, 0);
      const Clock::time_point asked = Clock::now();
      EXPECT_EQ(bench.stop(), 0) << bench.daemon().output();
      stopped.add(std::chrono::duration<double, std::milli>(Clock::now() - asked).count());
      EXPECT_TRUE(process_ended(guardian)) << "the guardian outlived horizond's exit";
      EXPECT_TRUE(all_off(bench.rig().relay_state));
      EXPECT_NE(bench.daemon().output().find(
                    "the lamp guardian switched every lamp off again and exited"),
                std::string::npos)
          << bench.daemon().output();
    }
    std::cout << "[ figures  ] SIGTERM during a lamp to horizond's exit, guardian gone: "
              << stopped.describe() << std::endl;
  });
}

// The guardian killed under a running horizond, during a lamp: the lamp goes
// off at once, its job fails, GET /status says why, new jobs are refused
// until a restart, and the restart brings a new guardian.
TEST(Guardian, AKilledGuardianLocksTheLampsOutUntilARestart) {
  run_or_fail([] {
    BenchDaemon bench(lamp_rig());
    bench.start();
    const std::string id = light_lamp_n(bench);
    const pid_t guardian = bench.daemon().guardian_pid();
    const Clock::time_point killed = Clock::now();
    ASSERT_EQ(::kill(guardian, SIGKILL), 0);
    const std::optional<double> off_ms = ms_until_all_off(bench.rig().relay_state, killed);
    ASSERT_TRUE(off_ms);
    EXPECT_LE(*off_ms, kPromiseMs);
    std::cout << "[ figures  ] guardian killed during a lamp: every relay off after " << *off_ms
              << " ms" << std::endl;

    const nlohmann::json done = wait_job_done(bench.events(), id);
    EXPECT_EQ(done.value("state", ""), "failed") << done;
    EXPECT_EQ(done["failure"].value("code", ""), "locked_out") << done;
    const Reply status = bench.api().get("/status");
    ASSERT_EQ(status.status, 200);
    const std::string warnings = status.json["warnings"].dump();
    EXPECT_NE(warnings.find("the lamp guardian (pid " + std::to_string(guardian) +
                            ") was killed by signal 9"),
              std::string::npos)
        << warnings;
    wait_idle_after(bench.api(), id);
    const Reply refused = bench.api().post("/calibrations", {{"name", "no-guardian"}});
    EXPECT_EQ(refused.status, 409) << refused.body;
    EXPECT_EQ(refused.code(), "locked_out") << refused.body;

    EXPECT_EQ(bench.stop(), 0) << bench.daemon().output();
    EXPECT_NE(bench.daemon().output().find("was killed by signal 9"), std::string::npos);
    bench.start();
    EXPECT_GT(bench.daemon().guardian_pid(), 0);
    EXPECT_EQ(bench.api().get("/status").json["warnings"], nlohmann::json::array());
    EXPECT_EQ(bench.stop(), 0);
  });
}

}  // namespace
}  // namespace horizon::integration
