#include "horizon/daemon/app/service_notifier.hpp"

#include <spdlog/spdlog.h>
#include <systemd/sd-daemon.h>

#include <algorithm>

namespace horizon::daemon {

namespace {

class SystemdNotifier final : public ServiceNotifier {
 public:
  void notify(const std::string& assignment) override {
    const int sent = sd_notify(0, assignment.c_str());
    if (sent < 0) {
      spdlog::warn("cannot tell systemd \"{}\" (sd_notify: error {})", assignment, -sent);
    }
  }

  std::optional<std::chrono::microseconds> watchdog_period() const override {
    std::uint64_t usec = 0;
    if (sd_watchdog_enabled(0, &usec) <= 0 || usec == 0) {
      return std::nullopt;
    }
    return std::chrono::microseconds(usec);
  }
};

}  // namespace

std::shared_ptr<ServiceNotifier> systemd_notifier() {
  return std::make_shared<SystemdNotifier>();
}

std::chrono::milliseconds heartbeat_interval_for(std::chrono::microseconds period) {
  return std::max(std::chrono::milliseconds(1),
                  std::chrono::duration_cast<std::chrono::milliseconds>(period / 2));
}

}  // namespace horizon::daemon
