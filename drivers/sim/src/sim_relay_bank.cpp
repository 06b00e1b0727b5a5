#include "horizon/sim/sim_relay_bank.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "horizon/drivers/hardware_fault.hpp"
#include "horizon/json/bounded_parse.hpp"

namespace horizon::sim {

namespace {

using drivers::FaultCode;
using drivers::HardwareFault;

constexpr const char* kStateFormat = "horizon-sim-relays/1";

void fsync_path(const std::filesystem::path& path, int flags) {
  const int fd = ::open(path.c_str(), flags);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

// A temporary name no other writer uses at the same time: two boards may
// write one state file at once (horizond's lamp guardian and systemd's
// ExecStopPost all-off after a watchdog abort), and a shared name would let
// one rename the other's half-written file or find it gone.
std::filesystem::path temporary_for(const std::filesystem::path& file) {
  static std::atomic<unsigned> writes{0};
  return file.string() + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(++writes);
}

// Temporary file, fsync, rename, fsync of the folder: a crash leaves the old
// state or the new one, never half of either.
void write_atomically(const std::filesystem::path& file, const std::string& text) {
  const std::filesystem::path temporary = temporary_for(file);
  std::error_code ignored;  // a missing folder shows as the write failing below
  if (file.has_parent_path()) {
    std::filesystem::create_directories(file.parent_path(), ignored);
  }
  {
    std::ofstream out(temporary, std::ios::trunc);
    out << text;
    if (!out.flush()) {
      std::filesystem::remove(temporary, ignored);  // each name is used once: none may pile up
      throw HardwareFault(FaultCode::IoError,
                          "cannot write the sim relay state " + temporary.string());
    }
  }
  fsync_path(temporary, O_RDONLY);
  std::filesystem::rename(temporary, file);
  const std::filesystem::path folder = file.has_parent_path() ? file.parent_path() : ".";
  fsync_path(folder, O_RDONLY | O_DIRECTORY);
}

}  // namespace

std::vector<bool> read_relay_state(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) {
    return {};
  }
  try {
    const nlohmann::json json = bounded_json::parse(in);
    if (json.value("format", "") != kStateFormat) {
      throw std::runtime_error("not a " + std::string(kStateFormat) + " file");
    }
    return json.at("channels").get<std::vector<bool>>();
  } catch (const std::exception& error) {
    throw HardwareFault(FaultCode::IoError,
                        "sim relay state " + file.string() + " is unreadable: " + error.what());
  }
}

SimRelayBank::SimRelayBank(SimRelayParams params, std::shared_ptr<SimBench> bench)
    : params_(std::move(params)), bench_(std::move(bench)), contacts_(params_.channels, false) {
  if (params_.channels <= 0) {
    throw std::invalid_argument("a relay bank needs at least one channel");
  }
  if (params_.lamp_of_channel.empty()) {
    for (int i = 0; i < params_.channels; ++i) {
      params_.lamp_of_channel.push_back(i);
    }
  }
  load_state();
  commanded_ = contacts_;
  drive_lamps();
}

void SimRelayBank::load_state() {
  if (params_.state_file.empty()) {
    return;
  }
  const std::vector<bool> saved = read_relay_state(params_.state_file);
  for (std::size_t i = 0; i < saved.size() && i < contacts_.size(); ++i) {
    contacts_[i] = saved[i];
  }
}

void SimRelayBank::save_state() const {
  if (params_.state_file.empty()) {
    return;
  }
  const nlohmann::json json{{"format", kStateFormat}, {"channels", contacts_}};
  write_atomically(params_.state_file, json.dump() + "\n");
}

void SimRelayBank::drive_lamps() const {
  if (!bench_) {
    return;
  }
  for (int channel = 0; channel < params_.channels; ++channel) {
    const int lamp = params_.lamp_of_channel[static_cast<std::size_t>(channel)];
    if (lamp >= 0 && lamp < bench_->lamp_count()) {
      bench_->set_lamp(lamp,
                       contacts_[static_cast<std::size_t>(channel)] && !dead_lamps_.count(channel));
    }
  }
}

void SimRelayBank::check_channel(int channel) const {
  if (channel < 0 || channel >= params_.channels) {
    throw std::out_of_range("relay channel " + std::to_string(channel) + " out of range (0.." +
                            std::to_string(params_.channels - 1) + ")");
  }
}

void SimRelayBank::check_present() const {
  if (unplugged_) {
    throw HardwareFault(FaultCode::DeviceGone, "the sim relay board was unplugged; reconnect it");
  }
}

void SimRelayBank::apply(int channel, bool on) {
  const bool applied = !stuck_.count(channel);
  if (applied) {
    contacts_[static_cast<std::size_t>(channel)] = on;
  }
  commanded_[static_cast<std::size_t>(channel)] = on;
  log_.push_back({std::chrono::steady_clock::now(), channel, on, applied});
  if (log_.size() > kLogLimit) {
    log_.pop_front();
  }
}

void SimRelayBank::set(int channel, bool on) {
  check_channel(channel);
  const std::lock_guard lock(mutex_);
  check_present();
  apply(channel, on);
  save_state();
  drive_lamps();
}

void SimRelayBank::all_off() {
  const std::lock_guard lock(mutex_);
  check_present();
  for (int channel = 0; channel < params_.channels; ++channel) {
    apply(channel, false);
  }
  save_state();
  drive_lamps();
}

std::optional<std::vector<bool>> SimRelayBank::read_back() {
  const std::lock_guard lock(mutex_);
  check_present();
  return contacts_;
}

std::string SimRelayBank::describe() const {
  std::string text = "sim relay bank (" + std::to_string(params_.channels) + " channels";
  if (!params_.state_file.empty()) {
    text += ", state in " + params_.state_file.string();
  }
  return text + ")";
}

std::vector<RelaySwitch> SimRelayBank::log() const {
  const std::lock_guard lock(mutex_);
  return {log_.begin(), log_.end()};
}

void SimRelayBank::clear_log() {
  const std::lock_guard lock(mutex_);
  log_.clear();
}

std::vector<bool> SimRelayBank::contacts() const {
  const std::lock_guard lock(mutex_);
  return contacts_;
}

std::vector<bool> SimRelayBank::commanded() const {
  const std::lock_guard lock(mutex_);
  return commanded_;
}

void SimRelayBank::stick(int channel) {
  check_channel(channel);
  const std::lock_guard lock(mutex_);
  stuck_.insert(channel);
}

void SimRelayBank::kill_lamp(int channel) {
  check_channel(channel);
  const std::lock_guard lock(mutex_);
  dead_lamps_.insert(channel);
  drive_lamps();
}

void SimRelayBank::repair(int channel) {
  check_channel(channel);
  const std::lock_guard lock(mutex_);
  stuck_.erase(channel);
  dead_lamps_.erase(channel);
  drive_lamps();
}

void SimRelayBank::unplug() {
  const std::lock_guard lock(mutex_);
  unplugged_ = true;
}

void SimRelayBank::plug_in() {
  const std::lock_guard lock(mutex_);
  unplugged_ = false;
}

}  // namespace horizon::sim
