#pragma once

// What the tests do to the bench through the API, the way a technician's
// client would: start a job, answer its prompts, wait for its end, inject
// the sim bench's faults, read its relay board; and what they check on disk.

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "api_client.hpp"

namespace horizon::integration {

namespace fs = std::filesystem;

inline const std::vector<std::string> kLampNames{"N", "NE", "E", "SE", "S", "SW", "W", "NW"};

// POST /calibrations or /sessions {"name"}; the new id, or throws with the reply.
std::string start_calibration(const ApiClient& api, const std::string& name);
std::string start_capture(const ApiClient& api, const std::string& name);
std::string resume_session(const ApiClient& api, const std::string& id);

// Waits for the next prompt event (from *cursor) and answers it with
// POST /continue {"prompt_id"}; its kind. Throws when none comes in time.
std::string answer_next_prompt(const ApiClient& api, EventStream& events, std::size_t& cursor,
                               std::chrono::milliseconds timeout = std::chrono::seconds(60));

// The job_done event of job `id` (its data); throws when it does not come.
// `from`: the index of the first event to look at (EventStream::mark()).
nlohmann::json wait_job_done(EventStream& events, const std::string& id, std::size_t from = 0,
                             std::chrono::milliseconds timeout = std::chrono::seconds(120));

// Polls GET /status until the sequencer is idle with `id` as its last job.
// horizond publishes job_done and the idle state event just before it frees
// the job slot, so a job started on either event alone can meet 409 busy;
// the status turns idle only once the slot is free.
void wait_idle_after(const ApiClient& api, const std::string& id,
                     std::chrono::milliseconds timeout = std::chrono::seconds(30));

// Answers every prompt (from event index `from`) until job `id` ends; the
// job_done data and the prompt kinds in the order they came. Returns once
// the sequencer is idle again.
struct JobOutcome {
  nlohmann::json done;
  std::vector<std::string> prompts;
};
JobOutcome run_job(const ApiClient& api, EventStream& events, const std::string& id,
                   std::size_t from, std::chrono::milliseconds timeout = std::chrono::seconds(120));

// The progress event of job `id` that names `lamp`; throws when none comes.
Event wait_progress_at_lamp(EventStream& events, const std::string& id, const std::string& lamp,
                            std::size_t from = 0,
                            std::chrono::milliseconds timeout = std::chrono::seconds(60));

// POST /sim/faults; throws unless it is accepted.
void inject_faults(const ApiClient& api, const nlohmann::json& faults);

struct RelaySwitchLog {
  double t_ms = 0.0;  // the daemon's steady clock (CLOCK_MONOTONIC), ms
  int channel = 0;
  bool on = false;
  bool applied = true;
};
struct SimRelays {
  std::vector<bool> contacts;
  std::vector<RelaySwitchLog> log;
};
SimRelays sim_relays(const ApiClient& api);  // GET /sim/relays

// This process's steady clock in ms, comparable with the relay log's t_ms
// because both are CLOCK_MONOTONIC, which Linux shares between processes.
double steady_ms(std::chrono::steady_clock::time_point when = std::chrono::steady_clock::now());

// The session folder and its manifest, read from the state directory.
fs::path session_folder(const fs::path& state_dir, const std::string& id);
nlohmann::json read_manifest(const fs::path& session);

// Every image the manifest lists ("white", "target", "dark", ...) whose file
// is missing or whose sha256 differs: the lines of a failure message.
std::vector<std::string> manifest_mismatches(const fs::path& session);

// sha256 of each listed target image, by lamp.
std::map<std::string, std::string> target_checksums(const fs::path& session);

// The maps' image files a comparison covers: horizon/<DIR>.png for the eight
// directions, normals.png, albedo.png.
std::vector<std::string> map_image_files();
// The files of `files` whose bytes differ between the two folders (or that
// are missing from either).
std::vector<std::string> differing_files(const fs::path& a, const fs::path& b,
                                         const std::vector<std::string>& files);

std::string join_lines(const std::vector<std::string>& lines);

}  // namespace horizon::integration
