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

// `horizon sessions` listed everything, but some sessions are unreadable or
// damaged (docs/api.md): the table shows why, and stderr says how many.
inline constexpr int kExitRecordsDamaged = 2;
// "1 unreadable, 2 damaged (see NOTE): ...", or "" when every session is sound.
std::string troubled_sessions_summary(const nlohmann::json& sessions);

// Each returns the exit status (0, or 1 with the reason on `errors`;
// run_sessions 2 as kExitRecordsDamaged says).
int run_status(DaemonClient& daemon, bool as_json, std::ostream& out, std::ostream& errors);
int run_sessions(DaemonClient& daemon, bool as_json, std::ostream& out, std::ostream& errors);
int run_cancel(DaemonClient& daemon, std::ostream& out, std::ostream& errors);

}  // namespace horizon::client
