#include "bench_daemon.hpp"

#include <fstream>

#include "bench_jobs.hpp"
#include "prepared_bench.hpp"

namespace horizon::integration {

BenchDaemon::BenchDaemon(RigOptions options)
    : options_(std::move(options)), rig_(write_rig(dir_.path(), options_)) {}

BenchDaemon::~BenchDaemon() {
  events_.reset();
  daemon_.reset();
}

void BenchDaemon::use_prepared_calibration() {
  copy_calibration(prepared_bench(), rig_.state_dir);
}

void BenchDaemon::change_options(const RigOptions& options) {
  options_ = options;
  std::ofstream(rig_.config, std::ios::trunc) << sim_rig_json(options_, rig_).dump(2) << "\n";
}

void BenchDaemon::start() {
  events_.reset();
  daemon_ = std::make_unique<DaemonProcess>(rig_);
  daemon_->start();
  api_ = std::make_unique<ApiClient>(rig_.port, "");
  events_ = std::make_unique<EventStream>(rig_.port, 0);
}

int BenchDaemon::stop() {
  events_.reset();
  return daemon_->stop();
}

int BenchDaemon::kill_hard() {
  events_.reset();
  return daemon_->kill_hard();
}

int BenchDaemon::kill_with(int signal) {
  events_.reset();
  return daemon_->kill_with(signal);
}

fs::path BenchDaemon::session(const std::string& id) const {
  return session_folder(rig_.state_dir, id);
}

}  // namespace horizon::integration
