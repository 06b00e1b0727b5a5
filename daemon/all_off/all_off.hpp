#pragma once

// `horizond --all-off --config RIG.json`: switches every lamp of a rig off and
// exits. systemd's ExecStopPost runs it after the daemon stops or crashes,
// since the kernel leaves GPIO lines as a dead process left them.

#include <iosfwd>
#include <string>

namespace horizon::daemon {

// Opens the rig's relays alone (never the camera), switches every channel off
// through a lamp guard, which checks the read-back where the board has one,
// and says what it did on `out`. Returns the exit status: 0 when all is off,
// 1 for a device fault, 2 for an invalid config; the reason goes to `err`,
// naming the config path.
int run_all_off(const std::string& config_path, std::ostream& out, std::ostream& err);

}  // namespace horizon::daemon
