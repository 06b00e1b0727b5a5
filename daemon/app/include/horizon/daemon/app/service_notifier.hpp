#pragma once

// What horizond tells its service manager (systemd's Type=notify): READY=1 once
// the API listens, STATUS=<the current step>, WATCHDOG=1 from the sequencer's
// heartbeat, STOPPING=1 at shutdown. A seam, so tests can record the messages
// in-process; the real one is sd_notify(3).

#include <chrono>
#include <memory>
#include <optional>
#include <string>

namespace horizon::daemon {

class ServiceNotifier {
 public:
  virtual ~ServiceNotifier() = default;
  // One assignment, e.g. "READY=1" or "STATUS=capturing: target under lamp NE".
  virtual void notify(const std::string& assignment) = 0;
  // The watchdog period the manager expects pings within (WATCHDOG_USEC),
  // or nothing when no watchdog is set for this process.
  virtual std::optional<std::chrono::microseconds> watchdog_period() const = 0;
};

// sd_notify(0, ...) and sd_watchdog_enabled(0, ...): silent without NOTIFY_SOCKET.
std::shared_ptr<ServiceNotifier> systemd_notifier();

// How often to ping a watchdog of `period`: half of it, so one late ping is no
// restart; at least 1 ms.
std::chrono::milliseconds heartbeat_interval_for(std::chrono::microseconds period);

}  // namespace horizon::daemon
