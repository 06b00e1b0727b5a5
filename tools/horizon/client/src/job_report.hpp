#pragma once

// How a job's end reads on the terminal: where a complete session's maps and
// preview are, or the daemon's reason for a failed or interrupted one.

#include <nlohmann/json.hpp>
#include <ostream>
#include <string>

#include "horizon/client/daemon_client.hpp"
#include "horizon/client/job.hpp"

namespace horizon::client {

struct JobEnd {
  JobKind kind;
  std::string id;
  std::string state;       // "complete", "failed", "interrupted"
  nlohmann::json failure;  // {code, message} or null
};

// Prints the outcome (stdout when complete, else stderr); returns the exit status.
int report_job_end(DaemonClient& daemon, const JobEnd& end, std::ostream& out,
                   std::ostream& errors);

}  // namespace horizon::client
