#pragma once

// A fake of the machine's GPIO chips behind the GPIO seam, behaving as the
// kernel does: chips with names, labels and line counts; lines held by other
// consumers; requests refused with EBUSY/EINVAL; active-low inverting between
// the logical values and the electrical level; inputs whose level follows a
// script on a virtual clock (button presses with contact bounce). Every
// state-changing call is logged as one line of text, so tests can assert the
// exact sequence.

#include <chrono>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "horizon/drivers/gpio/gpio_operator_input.hpp"
#include "horizon/drivers/gpio/gpio_port.hpp"

namespace horizon::drivers::fakes {

// Virtual time: sleep_for advances it at once and runs the actions it passes.
class FakeClock final : public PollClock {
 public:
  std::chrono::steady_clock::time_point now() override { return now_; }
  void sleep_for(std::chrono::milliseconds duration) override;

  std::chrono::milliseconds elapsed() const;  // since construction
  // Runs `action` when the elapsed time first reaches `when`.
  void at(std::chrono::milliseconds when, std::function<void()> action);
  int sleeps() const { return sleeps_; }

 private:
  std::chrono::steady_clock::time_point start_{std::chrono::hours(1)};
  std::chrono::steady_clock::time_point now_{start_};
  std::vector<std::pair<std::chrono::milliseconds, std::function<void()>>> actions_;
  int sleeps_ = 0;
};

struct FakeRequestRecord {
  std::string chip;
  std::string consumer;
  GpioDirection direction = GpioDirection::Output;
  std::vector<unsigned> offsets;
  std::vector<bool> active_low;
  std::vector<bool> initial_values;
  std::vector<GpioBias> bias;
};

// A level change of an input at a time on the fake clock.
struct LevelChange {
  std::chrono::milliseconds at;
  bool high;
};

class FakeGpio final : public GpioChipPort {
 public:
  // Adds /dev/<name>.
  FakeGpio& add_chip(const std::string& name, const std::string& label, unsigned num_lines);
  // The line is held by another process (or the kernel, with an empty name).
  void hold_line(const std::string& chip, unsigned offset, const std::string& consumer);
  // open() of the chip fails with `error` (e.g. EACCES).
  void fail_open(const std::string& chip, int error);
  // The next request on the chip fails with `error` (e.g. EBUSY: a race).
  void fail_next_request(const std::string& chip, int error);
  // From now on every set/get on the chip fails with `error` (ENODEV: unplugged).
  void fail_line_operations(const std::string& chip, int error);

  // The electrical level the outside world drives on an input when no script
  // says otherwise. Without one the input follows its pull resistor (low if none).
  void set_level(const std::string& chip, unsigned offset, bool high);
  // Level changes of an input at times on the clock, in order.
  void script_level(const std::string& chip, unsigned offset, std::vector<LevelChange> changes);
  // The electrical level of a line now: driven, scripted or set.
  bool level(const std::string& chip, unsigned offset);

  FakeClock& clock() { return clock_; }
  const std::vector<std::string>& calls() const { return calls_; }
  // The calls without the reads ("get ..."), which polling repeats.
  std::vector<std::string> calls_except_reads() const;
  const std::vector<FakeRequestRecord>& requests() const { return requests_; }

  std::vector<std::string> chip_paths() override;
  std::unique_ptr<GpioChip> open_chip(const std::string& path) override;

  // For the fake's own chips and requests.
  struct Line {
    std::string other_consumer;
    bool held_by_other = false;
    bool requested = false;  // by this process
    std::string consumer;    // of this process's request
    bool output = false;
    bool active_low = false;
    bool high = false;                  // driven by this process (outputs)
    GpioBias bias = GpioBias::AsIs;     // requested pull resistor
    std::optional<bool> outside_level;  // what the outside world drives on an input
    std::vector<LevelChange> script;
  };
  struct Chip {
    std::string name;
    std::string label;
    unsigned num_lines = 0;
    std::map<unsigned, Line> lines;
    int open_error = 0;
    int next_request_error = 0;
    int line_error = 0;
  };
  Chip& chip(const std::string& name);
  void log(std::string call) { calls_.push_back(std::move(call)); }
  bool logical(const Chip& chip, unsigned offset);
  void record(FakeRequestRecord request) { requests_.push_back(std::move(request)); }

 private:
  std::vector<Chip> chips_;
  std::vector<std::string> calls_;
  std::vector<FakeRequestRecord> requests_;
  FakeClock clock_;
};

// "5,6,13"; "1,0,1" for bools; "up,down,as-is" for biases.
std::string joined(const std::vector<unsigned>& values);
std::string joined(const std::vector<bool>& values);
std::string joined(const std::vector<GpioBias>& values);

}  // namespace horizon::drivers::fakes
