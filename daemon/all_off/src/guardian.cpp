#include "horizon/daemon/all_off/guardian.hpp"

#include <poll.h>
#include <spawn.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <ostream>
#include <stdexcept>
#include <system_error>

#include "horizon/daemon/all_off/all_off.hpp"

extern char** environ;

namespace horizon::daemon {

namespace {

constexpr char kArmed = 'A';     // guardian -> daemon, once
constexpr char kStopping = 'S';  // daemon -> guardian, at a clean stop
// What stops a daemon from a terminal or a service manager: the guardian
// outlives them all, so it is still there to act.
constexpr std::array kIgnoredSignals{SIGTERM, SIGINT,  SIGHUP,  SIGQUIT,
                                     SIGTSTP, SIGTTIN, SIGTTOU, SIGPIPE};
// PR_SET_PDEATHSIG's signal: its handler only interrupts poll().
constexpr int kParentDiedSignal = SIGUSR1;

void on_parent_died(int /*signal*/) {}

int milliseconds_left(std::chrono::steady_clock::time_point deadline) {
  const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
      deadline - std::chrono::steady_clock::now());
  return static_cast<int>(std::max<std::chrono::milliseconds::rep>(left.count(), 0));
}

void arm() {
  struct sigaction ignore {};
  ignore.sa_handler = SIG_IGN;
  sigemptyset(&ignore.sa_mask);
  for (const int signal : kIgnoredSignals) {
    ::sigaction(signal, &ignore, nullptr);
  }
  struct sigaction wake {};
  wake.sa_handler = on_parent_died;  // no SA_RESTART: poll() returns EINTR
  sigemptyset(&wake.sa_mask);
  ::sigaction(kParentDiedSignal, &wake, nullptr);
  sigset_t none;
  sigemptyset(&none);
  ::sigprocmask(SIG_SETMASK, &none, nullptr);
  ::prctl(PR_SET_NAME, "horizond-guard", 0, 0, 0);
  // A parent that died before this line is caught by the first getppid().
  ::prctl(PR_SET_PDEATHSIG, kParentDiedSignal, 0, 0, 0);
}

// posix_spawn of `program` with `argv`, `child_end` as its kGuardianLinkFd and only 0,
// 1 and 2 besides, every signal unblocked and at its default action (the
// daemon blocks SIGTERM and SIGINT for its sigwait and ignores SIGPIPE).
pid_t spawn_guardian(const std::string& program, const std::vector<std::string>& argv,
                     int child_end) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, child_end, kGuardianLinkFd);
  posix_spawn_file_actions_addclosefrom_np(&actions, kGuardianLinkFd + 1);
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  sigset_t none;
  sigemptyset(&none);
  sigset_t all;
  sigfillset(&all);
  posix_spawnattr_setsigmask(&attributes, &none);
  posix_spawnattr_setsigdefault(&attributes, &all);
  posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  std::vector<char*> args;
  for (const std::string& arg : argv) {
    args.push_back(const_cast<char*>(arg.c_str()));
  }
  args.push_back(nullptr);
  pid_t pid = -1;
  const int error =
      ::posix_spawn(&pid, program.c_str(), &actions, &attributes, args.data(), environ);
  posix_spawnattr_destroy(&attributes);
  posix_spawn_file_actions_destroy(&actions);
  if (error != 0) {
    throw std::system_error(error, std::generic_category(), "cannot start " + program);
  }
  return pid;
}

std::string describe_wait_status(int status) {
  if (WIFEXITED(status)) {
    return "exited with status " + std::to_string(WEXITSTATUS(status));
  }
  if (WIFSIGNALED(status)) {
    return "was killed by signal " + std::to_string(WTERMSIG(status)) + " (" +
           ::strsignal(WTERMSIG(status)) + ")";
  }
  return "ended with wait status " + std::to_string(status);
}

}  // namespace

DaemonEnd wait_for_daemon_end(int link, const std::function<bool()>& parent_alive,
                              std::chrono::milliseconds check_every) {
  bool stopping = false;
  for (;;) {
    if (!parent_alive()) {
      return stopping ? DaemonEnd::Stopping : DaemonEnd::Died;
    }
    pollfd watch{link, POLLIN, 0};
    const int ready = ::poll(&watch, 1, static_cast<int>(check_every.count()));
    if (ready < 0 && errno != EINTR) {
      return DaemonEnd::Died;  // the link is unusable: act rather than wait for nothing
    }
    if (ready <= 0) {
      continue;  // the period passed, or the parent-death signal interrupted
    }
    std::array<char, 64> bytes{};
    const ssize_t got = ::read(link, bytes.data(), bytes.size());
    if (got == 0) {
      return stopping ? DaemonEnd::Stopping : DaemonEnd::Died;
    }
    if (got < 0) {
      if (errno == EINTR || errno == EAGAIN) {
        continue;
      }
      return DaemonEnd::Died;
    }
    stopping =
        stopping || std::memchr(bytes.data(), kStopping, static_cast<std::size_t>(got)) != nullptr;
  }
}

int guard_until_daemon_ends(int link, pid_t daemon, const std::function<bool()>& parent_alive,
                            const GuardianAction& action, std::ostream& log,
                            std::chrono::milliseconds check_every) {
  if (::send(link, &kArmed, 1, MSG_NOSIGNAL) != 1) {
    log << "horizond guardian: cannot tell horizond (pid " << daemon
        << ") it is armed: " << std::strerror(errno) << "\n";
  }
  const DaemonEnd end = wait_for_daemon_end(link, parent_alive, check_every);
  if (end == DaemonEnd::Died) {
    log << "horizond guardian: horizond (pid " << daemon << ") is gone; switching every lamp off\n";
    log.flush();
  }
  try {
    return action(end);
  } catch (const std::exception& error) {
    log << "horizond guardian: cannot switch the lamps off: " << error.what() << "\n";
  }
  return kAllOffDeviceFault;
}

int run_guardian(int link, const GuardianAction& action, std::ostream& log,
                 const GuardianTiming& timing) {
  const pid_t daemon = ::getppid();
  arm();
  return guard_until_daemon_ends(
      link, daemon, [daemon] { return ::getppid() == daemon; }, action, log,
      timing.check_parent_every);
}

std::unique_ptr<Guardian> Guardian::start(const std::string& program,
                                          const std::vector<std::string>& argv,
                                          GuardianTiming timing) {
  std::array<int, 2> ends{-1, -1};
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, ends.data()) != 0) {
    throw std::system_error(errno, std::generic_category(), "socketpair");
  }
  pid_t pid = -1;
  try {
    pid = spawn_guardian(program, argv, ends[1]);
  } catch (...) {
    ::close(ends[0]);
    ::close(ends[1]);
    throw;
  }
  ::close(ends[1]);
  auto guardian = std::make_unique<Guardian>(pid, ends[0]);
  guardian->wait_until_armed(timing.arming);
  return guardian;
}

Guardian::Guardian(pid_t pid, int link) : pid_(pid), link_(link) {}

Guardian::~Guardian() {
  release(std::chrono::seconds(2));
}

void Guardian::wait_until_armed(std::chrono::milliseconds timeout) {
  pollfd watch{link_, POLLIN, 0};
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  int ready = 0;
  do {
    ready = ::poll(&watch, 1, milliseconds_left(deadline));
  } while (ready < 0 && errno == EINTR);
  char byte = 0;
  if (ready > 0 && ::read(link_, &byte, 1) == 1 && byte == kArmed) {
    return;
  }
  ::kill(pid_, SIGKILL);  // still our unreaped child: the pid cannot be another's
  const std::string how = ready == 0 ? "did not report armed in time" : reap();
  close_link();
  if (ready == 0) {
    reap();
  }
  released_ = how;
  throw std::runtime_error("the lamp guardian (pid " + std::to_string(pid_) +
                           ") did not start: it " + how);
}

void Guardian::close_link() {
  if (link_ >= 0) {
    ::close(link_);
    link_ = -1;
  }
}

std::string Guardian::release(std::chrono::milliseconds timeout) {
  if (released_) {
    return *released_;
  }
  bool gone = link_ < 0;
  if (!gone) {
    ::send(link_, &kStopping, 1, MSG_NOSIGNAL);
    // Not close(): the guardian's own exit then shows as end of file here.
    ::shutdown(link_, SHUT_WR);
    gone = wait_for_end_of_file(Clock::now() + timeout);
  }
  close_link();
  // A guardian still at work is left to finish: it is switching lamps off.
  released_ =
      gone ? reap()
           : "is still running after " +
                 std::to_string(std::chrono::duration_cast<std::chrono::seconds>(timeout).count()) +
                 " s";
  return *released_;
}

bool Guardian::wait_for_end_of_file(Clock::time_point deadline) const {
  std::array<char, 64> bytes{};
  for (;;) {
    pollfd watch{link_, POLLIN, 0};
    const int ready = ::poll(&watch, 1, milliseconds_left(deadline));
    if (ready < 0 && errno == EINTR) {
      continue;
    }
    if (ready <= 0) {
      return false;  // the deadline, or a link that cannot be watched
    }
    const ssize_t got = ::read(link_, bytes.data(), bytes.size());
    if (got <= 0 && !(got < 0 && errno == EINTR)) {
      return true;  // end of file (or a reset): the guardian's end is closed
    }
  }
}

std::string Guardian::reap() {
  const std::lock_guard lock(mutex_);
  if (!exit_) {
    int status = 0;
    pid_t got = -1;
    do {
      got = ::waitpid(pid_, &status, 0);
    } while (got < 0 && errno == EINTR);
    exit_ = got == pid_ ? describe_wait_status(status)
                        : "cannot be waited for (" + std::string(std::strerror(errno)) + ")";
  }
  return *exit_;
}

}  // namespace horizon::daemon
