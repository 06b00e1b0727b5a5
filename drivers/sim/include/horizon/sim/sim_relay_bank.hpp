#pragma once

// The sim relay backend: a relay board whose contacts drive the bench's lamps.
// Its state lives in a small file when one is given, standing in for the
// hardware: a new process reads it and sees the lamps a killed one left on.

#include <chrono>
#include <cstddef>
#include <deque>
#include <filesystem>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "horizon/drivers/relay_bank.hpp"
#include "horizon/sim/bench.hpp"

namespace horizon::sim {

struct SimRelayParams {
  int channels = 8;
  std::filesystem::path state_file;  // empty: the state is kept in memory only
  // The bench lamp each channel switches (-1: none); empty: channel i -> lamp i.
  std::vector<int> lamp_of_channel;
};

// One command to the board, as the board saw it.
struct RelaySwitch {
  std::chrono::steady_clock::time_point time;
  int channel;
  bool on;       // what was asked
  bool applied;  // false when a stuck relay ignored it
};

class SimRelayBank final : public drivers::RelayBank {
 public:
  explicit SimRelayBank(SimRelayParams params, std::shared_ptr<SimBench> bench = nullptr);

  int channel_count() const override { return params_.channels; }
  void set(int channel, bool on) override;
  void all_off() override;
  std::optional<std::vector<bool>> read_back() override;
  std::string describe() const override;

  // The last kLogLimit commands, oldest first (a sim daemon can run for
  // weeks as a demo; its log must not grow without bound).
  static constexpr std::size_t kLogLimit = 10000;
  std::vector<RelaySwitch> log() const;
  void clear_log();  // a fresh log (between a fuzzer's inputs, say); nothing else changes
  std::vector<bool> contacts() const;  // the physical state
  // What each channel was last told (a stuck relay's contacts may differ);
  // as the state file left it until the first command.
  std::vector<bool> commanded() const;

  // Faults. A stuck relay keeps its contacts where they are whatever it is told
  // (read_back shows it); a dead lamp switches but never lights.
  void stick(int channel);
  void kill_lamp(int channel);
  void repair(int channel);
  // The board vanishes from the bus: every call throws HardwareFault DeviceGone.
  void unplug();
  // ... and is plugged back in, its contacts as they were.
  void plug_in();

 private:
  void check_channel(int channel) const;
  void check_present() const;
  void apply(int channel, bool on);
  void load_state();
  void save_state() const;
  void drive_lamps() const;

  SimRelayParams params_;
  std::shared_ptr<SimBench> bench_;
  mutable std::mutex mutex_;
  std::vector<bool> contacts_;
  std::vector<bool> commanded_;
  std::deque<RelaySwitch> log_;
  std::set<int> stuck_;
  std::set<int> dead_lamps_;
  bool unplugged_ = false;
};

// Reads a relay state file ("horizon-sim-relays/1"); empty when there is none.
std::vector<bool> read_relay_state(const std::filesystem::path& file);

}  // namespace horizon::sim
