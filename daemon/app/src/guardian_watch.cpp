#include "guardian_watch.hpp"

#include <poll.h>
#include <sys/eventfd.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <exception>
#include <system_error>

namespace horizon::daemon::app_detail {

GuardianWatch::GuardianWatch(Guardian& guardian, std::function<void(const std::string&)> on_lost)
    : guardian_(guardian), on_lost_(std::move(on_lost)), wake_(::eventfd(0, EFD_CLOEXEC)) {
  if (wake_ < 0) {
    throw std::system_error(errno, std::generic_category(), "eventfd for the guardian's watch");
  }
  thread_ = std::jthread([this](const std::stop_token& stop) { run(stop); });
}

GuardianWatch::~GuardianWatch() {
  thread_.request_stop();
  const std::uint64_t one = 1;
  if (::write(wake_, &one, sizeof one) < 0) {
    // An eventfd far below its maximum cannot refuse; if it did the join
    // would hang for ever, and a crash is the safer end: the guardian acts.
    std::terminate();
  }
  thread_.join();
  ::close(wake_);
}

void GuardianWatch::run(const std::stop_token& stop) {
  std::array<pollfd, 2> watched{pollfd{guardian_.link(), POLLIN, 0}, pollfd{wake_, POLLIN, 0}};
  while (!stop.stop_requested()) {
    const int ready = ::poll(watched.data(), watched.size(), -1);
    if (ready < 0 && errno == EINTR) {
      continue;
    }
    if (stop.stop_requested()) {
      return;
    }
    if (ready < 0) {
      on_lost_(std::string("cannot be watched (poll: ") + std::strerror(errno) + ")");
      return;
    }
    std::array<char, 64> bytes{};
    const ssize_t got = ::read(guardian_.link(), bytes.data(), bytes.size());
    if (got > 0 || (got < 0 && (errno == EINTR || errno == EAGAIN))) {
      continue;  // the guardian says nothing after it armed; nothing to act on
    }
    // End of file (or a reset): its end closed, so it exited or is exiting.
    if (got == 0 || errno == ECONNRESET) {
      on_lost_(guardian_.reap());
    } else {
      on_lost_(std::string("cannot be read (") + std::strerror(errno) + ")");
    }
    return;
  }
}

}  // namespace horizon::daemon::app_detail
