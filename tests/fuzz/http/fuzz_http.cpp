// libFuzzer target: one request as anyone on the lab network could send it,
// through horizond's whole request path (the HTTP rules, every route of
// docs/api.md, the store, the sequencer and the lamp guard) on a small sim rig
// holding a calibration set and a processed session.
// HttpServer::exchange_offline runs it without a socket. In an input "@S"
// stands for the session's id and "@C" for the calibration set's, so the
// corpus reaches their routes.
//
// The promises checked on every input: the reply is a well-formed HTTP
// response; its status is not 500 (an exception no route expected); a JSON
// reply is valid JSON and an error names its code and says why; and once the
// harness has cancelled whatever job the request started, every lamp was last
// told to be off. Inputs stay independent: a started job is cancelled, every
// record but the seeds is removed, and the sim faults a request injected are
// repaired.

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "horizon/daemon/app/daemon.hpp"
#include "horizon/daemon/sequencer.hpp"
#include "horizon/drivers/sim_rig.hpp"
#include "horizon/sim/sim_relay_bank.hpp"
#include "http_target.hpp"

namespace {

using namespace std::chrono_literals;
using horizon::daemon::Daemon;
using horizon::daemon::Sequencer;
using horizon::daemon::SequencerStatus;
namespace fs = std::filesystem;

[[noreturn]] void fail(const std::string& why, std::string_view reply = {}) {
  std::fprintf(stderr, "fuzz_http: %s\n%.*s\n", why.c_str(),
               static_cast<int>(std::min<std::size_t>(reply.size(), 2000)), reply.data());
  std::abort();
}

fs::path scratch_folder() {
  const fs::path base =
      fs::is_directory("/dev/shm") ? fs::path("/dev/shm") : fs::temp_directory_path();
  std::string pattern = (base / "horizon-fuzz-http-XXXXXX").string();
  if (mkdtemp(pattern.data()) == nullptr) {
    fail("cannot create a scratch folder in " + base.string());
  }
  return pattern;
}

// The standard sim rig, small and fast (as the routes' tests run it).
horizon::config::RigConfig small_rig(const fs::path& dir) {
  horizon::config::RigConfig rig = horizon::drivers::default_sim_rig_config();
  auto& camera = std::get<horizon::config::SimCamera>(rig.camera.params);
  camera.width = 160;
  camera.height = 120;
  camera.latency_ms = 0.0;
  rig.camera.exposure_us = 2000.0;
  rig.timing.lamp_settle_ms = 10;
  rig.relays.params = horizon::config::SimRelays{(dir / "relays.state").string()};
  rig.state_dir = dir / "state";
  rig.api.port = 0;
  return rig;
}

// Runs a job to its end, answering every prompt; its id.
std::string run_job(Sequencer& sequencer, const std::string& id) {
  const auto deadline = std::chrono::steady_clock::now() + 300s;
  while (std::chrono::steady_clock::now() < deadline) {
    const SequencerStatus status = sequencer.status();
    if (!status.job && status.last_job && status.last_job->id == id) {
      if (status.last_job->state != "complete") {
        fail("the seed job " + id + " ended " + status.last_job->state);
      }
      return id;
    }
    if (status.prompt) {
      sequencer.answer_prompt(status.prompt->id);
    }
    std::this_thread::sleep_for(5ms);
  }
  fail("the seed job " + id + " did not end within 300 s");
}

struct Bench {
  fs::path dir = scratch_folder();
  std::unique_ptr<Daemon> daemon;
  std::string calibration_id;
  std::string session_id;

  Bench() {
    horizon::daemon::DaemonOptions options;
    options.source = "fuzz rig";
    options.port = 0;
    options.keep_alive = 1ms;  // an event stream's first chunk comes at once
    daemon = std::make_unique<Daemon>(small_rig(dir), std::move(options));
    seed();
  }
  ~Bench() {
    daemon.reset();
    std::error_code ignored;
    fs::remove_all(dir, ignored);
  }

  void seed() {
    Sequencer& sequencer = daemon->sequencer();
    calibration_id = run_job(sequencer, sequencer.start_calibration("fuzz"));
    session_id = run_job(sequencer, sequencer.start_capture("fuzz"));
  }
  horizon::sim::SimRelayBank& relays() const { return *daemon->sim()->relays; }
};

Bench* bench = nullptr;

void replace_all(std::string& text, std::string_view from, const std::string& to) {
  for (std::size_t at = text.find(from); at != std::string::npos;
       at = text.find(from, at + to.size())) {
    text.replace(at, from.size(), to);
  }
}

int status_of(std::string_view reply) {
  return std::atoi(std::string(reply.substr(9, 3)).c_str());
}

// A well-formed response: a status line, a head, and a valid JSON body when
// it says it is JSON (an error's with its code and a message).
void check_reply(std::string_view reply) {
  if (!(reply.starts_with("HTTP/1.1 ") || reply.starts_with("HTTP/1.0 ")) || reply.size() < 12) {
    fail("not an HTTP response", reply);
  }
  const int status = status_of(reply);
  if (status < 100 || status > 599) {
    fail("status out of range", reply);
  }
  if (status == 500) {
    fail("500: an exception no route expected", reply);
  }
  const std::size_t head_end = reply.find("\r\n\r\n");
  if (head_end == std::string_view::npos) {
    fail("no end of head", reply);
  }
  const std::string_view head = reply.substr(0, head_end);
  if (head.find("\r\nContent-Type: application/json") == std::string_view::npos) {
    return;
  }
  const nlohmann::json body = nlohmann::json::parse(reply.substr(head_end + 4), nullptr, false);
  if (body.is_discarded()) {
    fail("a JSON reply that is not JSON", reply);
  }
  if (status >= 400 &&
      !(body.is_object() && body.value("code", "") != "" && body.value("message", "") != "")) {
    fail("an error without its code and message", reply);
  }
}

// Every channel was last commanded off (a stuck relay may still hold its
// contacts; the guard reports that, and no software can do better).
void check_lamps_told_off() {
  const std::vector<bool> commanded = bench->relays().commanded();
  for (std::size_t channel = 0; channel < commanded.size(); ++channel) {
    if (commanded[channel]) {
      fail("lamp channel " + std::to_string(channel) + " was left on");
    }
  }
}

// Removes every record but the seeds: a job the request started, cancelled
// or ended by itself. Calibration sets have no DELETE route (they are the
// bench's history), and thousands of them would make every listing slower
// until the inputs timed out.
void forget_new_records() {
  const fs::path state = bench->dir / "state";
  for (const char* kind : {"sessions", "calibrations"}) {
    std::error_code error;
    for (const fs::directory_entry& record : fs::directory_iterator(state / kind, error)) {
      const std::string id = record.path().filename().string();
      if (id != bench->session_id && id != bench->calibration_id) {
        fs::remove_all(record.path(), error);
      }
    }
  }
}

// Cancels the job a request started, removes new records, repairs faults.
void restore() {
  Sequencer& sequencer = bench->daemon->sequencer();
  if (sequencer.cancel() && !sequencer.wait_idle(10s)) {
    fail("a cancelled job did not stop within 10 s");
  }
  forget_new_records();
  check_lamps_told_off();
  horizon::sim::SimRelayBank& relays = bench->relays();
  relays.clear_log();  // else GET /sim/relays grows to 10,000 switches over a run
  relays.plug_in();
  for (int channel = 0; channel < relays.channel_count(); ++channel) {
    relays.repair(channel);
  }
}

// A seed record deleted (by an id the harness did not recognise) is captured
// again, so later inputs still reach it.
void reseed_if_deleted() {
  const fs::path state = bench->dir / "state";
  if (!fs::exists(state / "calibrations" / bench->calibration_id) ||
      !fs::exists(state / "sessions" / bench->session_id)) {
    bench->seed();
  }
}

bool deletes_a_seed(std::string_view text) {
  while (text.starts_with("\r") || text.starts_with("\n")) {
    text.remove_prefix(1);
  }
  if (!text.starts_with("DELETE")) {
    return false;
  }
  // The request line as the routes see its path (a malformed escape is
  // refused before any route runs).
  const std::optional<std::string> line =
      horizon::daemon::api::wire::percent_decode(text.substr(0, text.find('\n')), false);
  return line && (line->find(bench->session_id) != std::string::npos ||
                  line->find(bench->calibration_id) != std::string::npos);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // The daemon's log would be most of the run's time and hide libFuzzer's.
  spdlog::set_level(spdlog::level::off);
  bench = new Bench();
  std::atexit([] { delete bench; });
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string text(reinterpret_cast<const char*>(data), size);
  replace_all(text, "@S", bench->session_id);
  replace_all(text, "@C", bench->calibration_id);
  if (deletes_a_seed(text)) {
    return -1;  // not added to the corpus; deleting a record is the routes' tests' job
  }
  check_reply(bench->daemon->http().exchange_offline(text));
  restore();
  if (text.find("DELETE") != std::string::npos) {
    reseed_if_deleted();
  }
  return 0;
}
