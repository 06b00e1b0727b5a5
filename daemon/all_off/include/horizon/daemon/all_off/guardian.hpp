#pragma once

// The lamp guardian: a small process horizond starts first, before it opens
// any device, that outlives it and switches every lamp off once it is gone,
// whatever ended it (SIGKILL, abort, a crash, a clean stop), with or without
// systemd. It is horizond itself (`/proc/self/exe --guardian --config RIG`),
// started with posix_spawn rather than a bare fork: horizond is never single-
// threaded (liblttng-ust, which libcamera links, starts two threads before
// main), and a forked copy of a threaded process may only do async-signal-safe
// work; exec also leaves the guardian none of the daemon's descriptors.
//
// The two are joined by a socket pair; the daemon's end is close-on-exec. The
// kernel closes it when the daemon exits for any reason, and the guardian reads
// end of file. While the daemon lives the guardian holds no device (GPIO lines
// and USB boards are exclusive); it ignores the signals a terminal or a
// service manager sends to stop the daemon (SIGTERM, SIGINT, SIGHUP, SIGQUIT,
// SIGTSTP), so it is still there to act. PR_SET_PDEATHSIG and a periodic
// getppid() also catch a death that leaves the link open (a forked child of
// the daemon still holding its end). The daemon sees the guardian die through
// the same link: its own end reads end of file.

#include <sys/types.h>

#include <chrono>
#include <functional>
#include <iosfwd>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace horizon::daemon {

struct GuardianTiming {
  // How long start() waits for the new guardian to say it is armed.
  std::chrono::milliseconds arming{std::chrono::seconds(5)};
  // How often the guardian checks its parent with getppid(), besides the
  // link and PR_SET_PDEATHSIG.
  std::chrono::milliseconds check_parent_every{250};
};

// How the guardian learnt that horizond is gone.
enum class DaemonEnd {
  Stopping,  // horizond said so first: a clean stop, its lamps already off
  Died,      // the link closed unannounced, or the parent changed
};

// What the guardian runs once horizond is gone: switch_every_lamp_off in
// horizond. Its return value is the guardian's exit status.
using GuardianAction = std::function<int(DaemonEnd)>;

// The descriptor the guardian program finds its end of the link on.
inline constexpr int kGuardianLinkFd = 3;

// The guardian's watch: blocks until the other end of `link` closes, or
// `parent_alive` (checked at least every `check_every`) says it is gone.
DaemonEnd wait_for_daemon_end(int link, const std::function<bool()>& parent_alive,
                              std::chrono::milliseconds check_every);

// The guardian once armed: tells the daemon it is armed, waits for the
// daemon's end, says on `log` what it does and runs `action`; its status.
// Apart from run_guardian so a test can run it in a thread on a socket pair.
int guard_until_daemon_ends(int link, pid_t daemon, const std::function<bool()>& parent_alive,
                            const GuardianAction& action, std::ostream& log,
                            std::chrono::milliseconds check_every);

// `horizond --guardian`: arms this process (the stop signals ignored,
// PR_SET_PDEATHSIG, the name "horizond-guard"), then guard_until_daemon_ends
// with its parent as the daemon. The exit status.
int run_guardian(int link, const GuardianAction& action, std::ostream& log,
                 const GuardianTiming& timing = {});

// How release() and reap() describe a guardian that switched every lamp off.
inline constexpr std::string_view kGuardianDone = "exited with status 0";

// The daemon's side of the link to its guardian.
class Guardian {
 public:
  // Spawns the guardian `program` with `argv` (argv[0] the name it shows),
  // its end of the link on kGuardianLinkFd and no other descriptor but 0, 1
  // and 2, and waits until it says it is armed: std::system_error when it
  // cannot be spawned, std::runtime_error when it exits or stays silent.
  static std::unique_ptr<Guardian> start(const std::string& program,
                                         const std::vector<std::string>& argv,
                                         GuardianTiming timing = {});

  // Takes over `pid` and the daemon's end `link` of a guardian that is
  // already armed (start() makes one; tests give a stand-in process).
  Guardian(pid_t pid, int link);
  // release() with a short wait, unless that was done.
  ~Guardian();
  Guardian(const Guardian&) = delete;
  Guardian& operator=(const Guardian&) = delete;

  pid_t pid() const { return pid_; }
  // The daemon's end: it reads end of file once the guardian is gone.
  int link() const { return link_; }

  // A clean stop, once the daemon has switched every lamp off and closed its
  // relays: tells the guardian, closes the link and waits up to `timeout` for
  // it to switch everything off again and exit. How it ended, to follow "the
  // lamp guardian (pid N) ": "exited with status 0", "was killed by signal 9
  // (Killed)", "is still running after 5 s".
  std::string release(std::chrono::milliseconds timeout);
  // After link() read end of file: waits for the guardian's exit, which is
  // under way, and says how it ended.
  std::string reap();

 private:
  using Clock = std::chrono::steady_clock;

  void wait_until_armed(std::chrono::milliseconds timeout);
  bool wait_for_end_of_file(Clock::time_point deadline) const;
  void close_link();

  pid_t pid_;
  int link_;
  std::mutex mutex_;  // guards exit_ and the waitpid calls
  std::optional<std::string> exit_;
  std::optional<std::string> released_;  // what release() said, once
};

}  // namespace horizon::daemon
