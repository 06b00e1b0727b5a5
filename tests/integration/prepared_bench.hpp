#pragma once

// A state directory with a complete calibration and one complete reference
// capture, made through horizond's API once and shared by the tests that do
// not need their own. ctest runs every test in a process of its own, so the
// state is kept in the build tree (tests/integration-cache/), keyed by the
// horizond binary and the rig, and made under a file lock when missing.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "daemon_process.hpp"

namespace horizon::integration {

struct PreparedBench {
  RigOptions options;  // the rig it was captured on
  fs::path state_dir;
  std::string calibration_id;
  std::string session_id;           // the reference capture of options.scene
  nlohmann::json calibration_done;  // the job_done events' data
  nlohmann::json capture_done;
  std::vector<std::string> calibration_prompts;  // prompt kinds, in order
  std::vector<std::string> capture_prompts;

  fs::path session() const;
  fs::path maps() const { return session() / "maps"; }
};

// Throws, with what went wrong and the daemon's output, when it cannot be made.
const PreparedBench& prepared_bench();

// The calibration set and the current-calibration pointer (no sessions, no
// lamp hours) copied into another state directory.
void copy_calibration(const PreparedBench& bench, const fs::path& state_dir);

}  // namespace horizon::integration
