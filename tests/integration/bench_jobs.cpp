#include "bench_jobs.hpp"

#include <fstream>
#include <iterator>
#include <stdexcept>
#include <thread>

#include "horizon/pipeline/io/sha256.hpp"

namespace horizon::integration {

namespace {

std::string reply_text(const Reply& reply) {
  return reply.status == 0 ? "no answer (" + reply.error + ")"
                           : std::to_string(reply.status) + " " + reply.body;
}

std::string started_id(const Reply& reply, const std::string& what) {
  if (reply.status != 202 || !reply.json.is_object() || !reply.json.contains("id")) {
    throw std::runtime_error(what + ": expected 202 {\"id\"}, got " + reply_text(reply));
  }
  return reply.json["id"].get<std::string>();
}

bool is_job_event(const Event& event, const std::string& type, const std::string& id) {
  return event.type == type && event.data.is_object() && event.data.value("id", "") == id;
}

std::string file_bytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// {"file", "sha256"} entries of images: white.<LAMP>, target.<LAMP>, dark, ...
void collect_images(const nlohmann::json& node, const std::string& name,
                    std::vector<std::pair<std::string, nlohmann::json>>& out) {
  if (!node.is_object()) {
    return;
  }
  if (node.contains("file") && node["file"].is_string()) {
    out.emplace_back(name, node);
    return;
  }
  for (const auto& [key, child] : node.items()) {
    collect_images(child, name.empty() ? key : name + "." + key, out);
  }
}

}  // namespace

void wait_idle_after(const ApiClient& api, const std::string& id,
                     std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  Reply status;
  while (std::chrono::steady_clock::now() < deadline) {
    status = api.get("/status");
    const nlohmann::json sequencer =
        status.json.is_object() ? status.json.value("sequencer", status.json) : nlohmann::json();
    const nlohmann::json last = sequencer.value("last_job", nlohmann::json());
    if (sequencer.value("state", "") == "idle" && last.is_object() && last.value("id", "") == id) {
      return;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  throw std::runtime_error("GET /status never said idle after job " + id + ": " +
                           reply_text(status));
}

std::string start_calibration(const ApiClient& api, const std::string& name) {
  return started_id(api.post("/calibrations", {{"name", name}}), "POST /calibrations");
}

std::string start_capture(const ApiClient& api, const std::string& name) {
  return started_id(api.post("/sessions", {{"name", name}}), "POST /sessions");
}

std::string resume_session(const ApiClient& api, const std::string& id) {
  return started_id(api.post("/sessions/" + id + "/resume"), "POST /sessions/" + id + "/resume");
}

std::string answer_next_prompt(const ApiClient& api, EventStream& events, std::size_t& cursor,
                               std::chrono::milliseconds timeout) {
  const std::optional<Event> prompt =
      events.next([](const Event& event) { return event.type == "prompt"; }, timeout, &cursor);
  if (!prompt) {
    throw std::runtime_error("no prompt came; events:\n" + events.describe());
  }
  const Reply reply = api.post("/continue", {{"prompt_id", prompt->data.at("id")}});
  if (reply.status < 200 || reply.status > 299) {
    throw std::runtime_error("POST /continue for prompt " + prompt->data.dump() + ": got " +
                             reply_text(reply));
  }
  return prompt->data.value("kind", "");
}

nlohmann::json wait_job_done(EventStream& events, const std::string& id, std::size_t from,
                             std::chrono::milliseconds timeout) {
  const std::optional<Event> done = events.next(
      [&](const Event& event) { return is_job_event(event, "job_done", id); }, timeout, &from);
  if (!done) {
    throw std::runtime_error("job " + id + " did not end in time; events:\n" + events.describe());
  }
  return done->data;
}

JobOutcome run_job(const ApiClient& api, EventStream& events, const std::string& id,
                   std::size_t from, std::chrono::milliseconds timeout) {
  JobOutcome outcome;
  std::size_t cursor = from;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    const std::optional<Event> event = events.next(
        [&](const Event& candidate) {
          return candidate.type == "prompt" || is_job_event(candidate, "job_done", id);
        },
        std::max(left, std::chrono::milliseconds(0)), &cursor);
    if (!event) {
      throw std::runtime_error("job " + id + " did not end in time; events:\n" + events.describe());
    }
    if (event->type == "job_done") {
      outcome.done = event->data;
      wait_idle_after(api, id);
      return outcome;
    }
    outcome.prompts.push_back(event->data.value("kind", ""));
    const Reply reply = api.post("/continue", {{"prompt_id", event->data.at("id")}});
    if (reply.status < 200 || reply.status > 299) {
      throw std::runtime_error("POST /continue for prompt " + event->data.dump() + ": got " +
                               reply_text(reply));
    }
  }
}

Event wait_progress_at_lamp(EventStream& events, const std::string& id, const std::string& lamp,
                            std::size_t from, std::chrono::milliseconds timeout) {
  const std::optional<Event> progress = events.next(
      [&](const Event& event) {
        return is_job_event(event, "progress", id) && event.data.value("lamp", "") == lamp;
      },
      timeout, &from);
  if (!progress) {
    throw std::runtime_error("no progress event at lamp " + lamp + "; events:\n" +
                             events.describe());
  }
  return *progress;
}

void inject_faults(const ApiClient& api, const nlohmann::json& faults) {
  const Reply reply = api.post("/sim/faults", faults);
  if (reply.status < 200 || reply.status > 299) {
    throw std::runtime_error("POST /sim/faults " + faults.dump() + ": got " + reply_text(reply));
  }
}

SimRelays sim_relays(const ApiClient& api) {
  const Reply reply = api.get("/sim/relays");
  if (reply.status != 200 || !reply.json.is_object()) {
    throw std::runtime_error("GET /sim/relays: got " + reply_text(reply));
  }
  SimRelays relays;
  relays.contacts = reply.json.at("contacts").get<std::vector<bool>>();
  for (const nlohmann::json& entry : reply.json.at("log")) {
    relays.log.push_back({entry.at("t_ms").get<double>(), entry.at("channel").get<int>(),
                          entry.at("on").get<bool>(), entry.value("applied", true)});
  }
  return relays;
}

double steady_ms(std::chrono::steady_clock::time_point when) {
  return std::chrono::duration<double, std::milli>(when.time_since_epoch()).count();
}

fs::path session_folder(const fs::path& state_dir, const std::string& id) {
  return state_dir / "sessions" / id;
}

nlohmann::json read_manifest(const fs::path& session) {
  std::ifstream in(session / "session.json");
  if (!in) {
    throw std::runtime_error("no session.json in " + session.string());
  }
  return nlohmann::json::parse(in);
}

std::vector<std::string> manifest_mismatches(const fs::path& session) {
  std::vector<std::pair<std::string, nlohmann::json>> images;
  collect_images(read_manifest(session).value("images", nlohmann::json::object()), "", images);
  std::vector<std::string> mismatches;
  for (const auto& [name, entry] : images) {
    const fs::path file = session / entry.at("file").get<std::string>();
    if (!fs::is_regular_file(file)) {
      mismatches.push_back(name + ": " + file.string() + " is listed but missing");
    } else if (pipeline::sha256_file(file) != entry.value("sha256", "")) {
      mismatches.push_back(name + ": " + file.string() + " does not have the listed sha256");
    }
  }
  return mismatches;
}

std::map<std::string, std::string> target_checksums(const fs::path& session) {
  std::map<std::string, std::string> sums;
  const nlohmann::json targets = read_manifest(session)
                                     .value("images", nlohmann::json::object())
                                     .value("target", nlohmann::json::object());
  for (const auto& [lamp, entry] : targets.items()) {
    sums[lamp] = pipeline::sha256_file(session / entry.at("file").get<std::string>());
  }
  return sums;
}

std::vector<std::string> map_image_files() {
  std::vector<std::string> files;
  for (const std::string& direction : kLampNames) {
    files.push_back("horizon/" + direction + ".png");
  }
  files.emplace_back("normals.png");
  files.emplace_back("albedo.png");
  return files;
}

std::vector<std::string> differing_files(const fs::path& a, const fs::path& b,
                                         const std::vector<std::string>& files) {
  std::vector<std::string> differing;
  for (const std::string& file : files) {
    if (!fs::is_regular_file(a / file) || !fs::is_regular_file(b / file)) {
      differing.push_back(file + " (missing)");
    } else if (file_bytes(a / file) != file_bytes(b / file)) {
      differing.push_back(file);
    }
  }
  return differing;
}

std::string join_lines(const std::vector<std::string>& lines) {
  std::string text;
  for (const std::string& line : lines) {
    text += "  " + line + "\n";
  }
  return text;
}

}  // namespace horizon::integration
