#pragma once

// Lamp bookkeeping across sessions: each bulb's accumulated on-time (the
// lamp-hours shown in status, with a warning past its rated life) and a
// duty-cycle budget so a 75 W halogen gets time to cool between long exposures.
// The totals survive restarts in STATE/lamps.json, written atomically.

#include <chrono>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "horizon/daemon/store/durable_writer.hpp"

namespace horizon::daemon {

struct LampLedgerParams {
  double bulb_life_hours = 2000.0;  // a typical halogen's rated life
  // At most this fraction of any window may be on-time, per lamp.
  double max_duty_cycle = 0.5;
  std::chrono::milliseconds duty_window{60000};
};

struct LampUsage {
  double on_seconds = 0.0;
  std::uint64_t switch_ons = 0;
  bool past_rated_life = false;
};

class LampLedger {
 public:
  using Clock = std::chrono::steady_clock;

  // Reads `file` when it exists (a damaged file is a std::runtime_error naming
  // it: the totals are not silently reset); lamps not in it start at zero.
  // Writes go through `writer` (the state directory's, so a test can fill the disk).
  LampLedger(std::filesystem::path file, std::vector<std::string> lamp_names,
             LampLedgerParams params = {},
             std::shared_ptr<const FileWriter> writer = system_file_writer());

  // One period a lamp was on. Adds to its total, remembers it for the duty
  // cycle and rewrites the file. Throws std::out_of_range for an unknown lamp,
  // and StoreError (DiskFull, Io) when the file cannot be written: the totals
  // in memory stay right and the next record writes them all.
  void record(const std::string& lamp, Clock::time_point on, Clock::time_point off);

  LampUsage usage(const std::string& lamp) const;
  std::map<std::string, LampUsage> all() const;
  // One sentence per lamp past its rated life, for status and the logs.
  std::vector<std::string> warnings() const;

  // How long to wait, from `now`, before switching `lamp` on for `planned` so
  // that its on-time within any duty window stays within the budget. A planned
  // period longer than the budget itself waits until the lamp has been off for
  // a whole window.
  std::chrono::milliseconds cooling_wait(const std::string& lamp, std::chrono::milliseconds planned,
                                         Clock::time_point now) const;

 private:
  struct Period {
    Clock::time_point on;
    Clock::time_point off;
  };
  struct Lamp {
    LampUsage usage;
    std::deque<Period> recent;  // within the last duty window
  };

  const Lamp& lamp_of(const std::string& name) const;
  Lamp& lamp_of(const std::string& name);
  void load();
  void save() const;
  std::chrono::nanoseconds on_time_within(const Lamp& lamp, Clock::time_point from,
                                          Clock::time_point to) const;

  std::filesystem::path file_;
  LampLedgerParams params_;
  DurableWriter disk_;
  mutable std::mutex mutex_;
  std::map<std::string, Lamp> lamps_;
};

}  // namespace horizon::daemon
