#pragma once

// `horizon status`, `horizon sessions` and `horizon cancel`: one request each,
// printed as a table a technician reads at a glance, or the daemon's own JSON
// (--json) for scripts.

#include <nlohmann/json.hpp>
#include <ostream>
#include <string>

#include "horizon/client/daemon_client.hpp"

namespace horizon::client {

// GET /status as text: state and job, step, prompt, last job, calibration age,
// the lamps with their lamp-hours, warnings. Missing keys are left out.
std::string format_status(const nlohmann::json& status);
// GET /sessions (an array, or {"sessions": [...]}) as a table, newest first.
std::string format_sessions(const nlohmann::json& sessions);
// "45 s", "12 min", "3 h 20 min", "9 days 4 h".
std::string format_age(double seconds);

// Each returns the exit status (0, or 1 with the reason on `errors`).
int run_status(DaemonClient& daemon, bool as_json, std::ostream& out, std::ostream& errors);
int run_sessions(DaemonClient& daemon, bool as_json, std::ostream& out, std::ostream& errors);
int run_cancel(DaemonClient& daemon, std::ostream& out, std::ostream& errors);

}  // namespace horizon::client
