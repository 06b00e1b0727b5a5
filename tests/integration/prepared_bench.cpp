#include "prepared_bench.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <fstream>
#include <functional>
#include <mutex>
#include <optional>
#include <stdexcept>

#include "bench_jobs.hpp"

namespace horizon::integration {

namespace {

constexpr const char* kRecord = "prepared.json";

// The binary and the rig: a rebuilt horizond or a changed rig makes a new bench.
std::string cache_key(const RigOptions& options) {
  const fs::path daemon = horizond_binary();
  const auto stamp = fs::last_write_time(daemon).time_since_epoch().count();
  const RigFiles placeholder{"rig.json", "state", "relays.state", 0};
  const std::string text = std::to_string(fs::file_size(daemon)) + "/" + std::to_string(stamp) +
                           "/" + sim_rig_json(options, placeholder).dump();
  return "bench-" + std::to_string(std::hash<std::string>{}(text));
}

class FileLock {
 public:
  explicit FileLock(const fs::path& file) : fd_(::open(file.c_str(), O_RDWR | O_CREAT, 0644)) {
    if (fd_ < 0 || ::flock(fd_, LOCK_EX) != 0) {
      throw std::runtime_error("cannot lock " + file.string());
    }
  }
  ~FileLock() { ::close(fd_); }
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;

 private:
  int fd_;
};

void require_complete(const JobOutcome& outcome, const std::string& what,
                      const DaemonProcess& daemon) {
  if (outcome.done.value("state", "") != "complete") {
    throw std::runtime_error("the reference " + what + " did not complete: " + outcome.done.dump() +
                             "\nhorizond said:\n" + daemon.output());
  }
}

nlohmann::json run_reference(const fs::path& folder, const RigOptions& options) {
  const RigFiles rig = write_rig(folder, options);
  DaemonProcess daemon(rig);
  daemon.start();
  const ApiClient api(daemon.port());
  EventStream events(daemon.port());
  std::size_t from = events.mark();
  const std::string calibration = start_calibration(api, "reference");
  const JobOutcome calibrated = run_job(api, events, calibration, from);
  require_complete(calibrated, "calibration", daemon);
  from = events.mark();
  const std::string session = start_capture(api, "reference");
  const JobOutcome captured = run_job(api, events, session, from);
  require_complete(captured, "capture", daemon);
  const int code = daemon.stop();
  if (code != 0) {
    throw std::runtime_error("horizond exited with " + std::to_string(code) +
                             " on SIGTERM after the reference capture:\n" + daemon.output());
  }
  return {{"calibration_id", calibration},
          {"session_id", session},
          {"calibration_done", calibrated.done},
          {"capture_done", captured.done},
          {"calibration_prompts", calibrated.prompts},
          {"capture_prompts", captured.prompts}};
}

PreparedBench bench_of(const fs::path& entry, const RigOptions& options) {
  std::ifstream in(entry / kRecord);
  const nlohmann::json record = nlohmann::json::parse(in);
  PreparedBench bench;
  bench.options = options;
  bench.state_dir = entry / "state";
  bench.calibration_id = record.at("calibration_id");
  bench.session_id = record.at("session_id");
  bench.calibration_done = record.at("calibration_done");
  bench.capture_done = record.at("capture_done");
  bench.calibration_prompts = record.at("calibration_prompts").get<std::vector<std::string>>();
  bench.capture_prompts = record.at("capture_prompts").get<std::vector<std::string>>();
  return bench;
}

PreparedBench make_or_reuse(const RigOptions& options) {
  const fs::path root = fs::path(HORIZON_BINARY_DIR) / "tests" / "integration-cache";
  fs::create_directories(root);
  const FileLock lock(root / "lock");
  const fs::path entry = root / cache_key(options);
  if (!fs::exists(entry / kRecord)) {
    for (const fs::directory_entry& old : fs::directory_iterator(root)) {
      if (old.is_directory()) {
        fs::remove_all(old.path());  // another build's bench, or a half-made one
      }
    }
    const fs::path building = root / (".building-" + std::to_string(::getpid()));
    fs::create_directories(building);
    const nlohmann::json record = run_reference(building, options);
    std::ofstream(building / kRecord) << record.dump(2) << "\n";
    fs::rename(building, entry);
  }
  return bench_of(entry, options);
}

}  // namespace

fs::path PreparedBench::session() const {
  return session_folder(state_dir, session_id);
}

const PreparedBench& prepared_bench() {
  static std::once_flag once;
  static std::optional<PreparedBench> bench;
  static std::string error;
  std::call_once(once, [] {
    try {
      bench = make_or_reuse(RigOptions{});
    } catch (const std::exception& failure) {
      error = failure.what();
    }
  });
  if (!bench) {
    throw std::runtime_error("could not prepare the reference bench: " + error);
  }
  return *bench;
}

void copy_calibration(const PreparedBench& bench, const fs::path& state_dir) {
  fs::create_directories(state_dir / "calibrations");
  fs::copy(bench.state_dir / "calibrations" / bench.calibration_id,
           state_dir / "calibrations" / bench.calibration_id, fs::copy_options::recursive);
  fs::copy_file(bench.state_dir / "current-calibration", state_dir / "current-calibration",
                fs::copy_options::overwrite_existing);
}

}  // namespace horizon::integration
