#include "fake_gpio.hpp"

#include <algorithm>
#include <cerrno>
#include <stdexcept>
#include <system_error>

namespace horizon::drivers::fakes {

namespace {

[[noreturn]] void fail(int error, const std::string& what) {
  throw std::system_error(error, std::system_category(), what);
}

const char* direction_name(GpioDirection direction) {
  return direction == GpioDirection::Output ? "output" : "input";
}

class FakeLineRequest final : public GpioLineRequest {
 public:
  FakeLineRequest(FakeGpio& gpio, std::string chip, std::vector<unsigned> offsets)
      : gpio_(gpio), chip_(std::move(chip)), offsets_(std::move(offsets)) {}
  ~FakeLineRequest() override { release(); }

  void set_values(const std::vector<bool>& values) override {
    std::string call = "set " + chip_;
    for (std::size_t i = 0; i < offsets_.size() && i < values.size(); ++i) {
      call += " " + std::to_string(offsets_[i]) + "=" + (values[i] ? "1" : "0");
    }
    gpio_.log(call);
    check_usable(values.size());
    FakeGpio::Chip& chip = gpio_.chip(chip_);
    for (std::size_t i = 0; i < offsets_.size(); ++i) {
      FakeGpio::Line& line = chip.lines[offsets_[i]];
      line.high = values[i] != line.active_low;
    }
  }

  std::vector<bool> get_values() override {
    gpio_.log("get " + chip_ + " " + joined(offsets_));
    check_usable(offsets_.size());
    std::vector<bool> values;
    for (const unsigned offset : offsets_) {
      values.push_back(gpio_.logical(gpio_.chip(chip_), offset));
    }
    return values;
  }

  void release() override {
    if (released_) {
      return;
    }
    released_ = true;
    gpio_.log("release " + chip_ + " " + joined(offsets_));
    for (const unsigned offset : offsets_) {
      gpio_.chip(chip_).lines[offset].requested = false;
    }
  }

 private:
  void check_usable(std::size_t value_count) {
    if (released_ || value_count != offsets_.size()) {
      throw std::logic_error("fake GPIO: use of a released request or wrong value count");
    }
    if (const int error = gpio_.chip(chip_).line_error) {
      fail(error, "fake line operation");
    }
  }

  FakeGpio& gpio_;
  std::string chip_;
  std::vector<unsigned> offsets_;
  bool released_ = false;
};

class FakeChip final : public GpioChip {
 public:
  FakeChip(FakeGpio& gpio, std::string name) : gpio_(gpio), name_(std::move(name)) {}
  ~FakeChip() override { gpio_.log("close " + name_); }

  GpioChipInfo info() override {
    const FakeGpio::Chip& chip = gpio_.chip(name_);
    return {chip.name, chip.label, chip.num_lines};
  }

  GpioLineInfo line_info(unsigned offset) override {
    FakeGpio::Chip& chip = gpio_.chip(name_);
    if (offset >= chip.num_lines) {
      fail(EINVAL, "fake line info");
    }
    const FakeGpio::Line& line = chip.lines[offset];
    if (line.held_by_other) {
      return {true, line.other_consumer};
    }
    return {line.requested, line.requested ? line.consumer : ""};
  }

  std::unique_ptr<GpioLineRequest> request_lines(const GpioLineRequestConfig& config) override {
    log_request(config);
    FakeGpio::Chip& chip = gpio_.chip(name_);
    if (const int error = std::exchange(chip.next_request_error, 0)) {
      fail(error, "fake request");
    }
    check_free(chip, config.offsets);
    for (std::size_t i = 0; i < config.offsets.size(); ++i) {
      FakeGpio::Line& line = chip.lines[config.offsets[i]];
      line.requested = true;
      line.consumer = config.consumer;
      line.active_low = config.active_low.at(i);
      line.output = config.direction == GpioDirection::Output;
      line.bias = config.bias.at(i);
      if (line.output) {
        line.high = config.initial_values.at(i) != line.active_low;
      }
    }
    return std::make_unique<FakeLineRequest>(gpio_, name_, config.offsets);
  }

 private:
  void log_request(const GpioLineRequestConfig& config) {
    std::string call = "request " + name_ + " " + direction_name(config.direction) +
                       " consumer=" + config.consumer + " lines=" + joined(config.offsets) +
                       " active_low=" + joined(config.active_low);
    if (std::any_of(config.bias.begin(), config.bias.end(),
                    [](GpioBias bias) { return bias != GpioBias::AsIs; })) {
      call += " bias=" + joined(config.bias);
    }
    if (config.direction == GpioDirection::Output) {
      call += " initial=" + joined(config.initial_values);
    }
    gpio_.log(call);
    gpio_.record({name_, config.consumer, config.direction, config.offsets, config.active_low,
                  config.initial_values, config.bias});
  }

  // As the kernel: the whole request fails if any line is bad or taken.
  static void check_free(FakeGpio::Chip& chip, const std::vector<unsigned>& offsets) {
    for (const unsigned offset : offsets) {
      if (offset >= chip.num_lines) {
        fail(EINVAL, "fake request");
      }
      const FakeGpio::Line& line = chip.lines[offset];
      if (line.held_by_other || line.requested) {
        fail(EBUSY, "fake request");
      }
    }
  }

  FakeGpio& gpio_;
  std::string name_;
};

}  // namespace

void FakeClock::sleep_for(std::chrono::milliseconds duration) {
  ++sleeps_;
  now_ += duration;
  while (true) {
    const auto due = std::find_if(actions_.begin(), actions_.end(),
                                  [&](const auto& action) { return action.first <= elapsed(); });
    if (due == actions_.end()) {
      return;
    }
    const std::function<void()> action = std::move(due->second);
    actions_.erase(due);
    action();
  }
}

std::chrono::milliseconds FakeClock::elapsed() const {
  return std::chrono::duration_cast<std::chrono::milliseconds>(now_ - start_);
}

void FakeClock::at(std::chrono::milliseconds when, std::function<void()> action) {
  actions_.emplace_back(when, std::move(action));
}

FakeGpio& FakeGpio::add_chip(const std::string& name, const std::string& label,
                             unsigned num_lines) {
  chips_.push_back({name, label, num_lines, {}, 0, 0, 0});
  return *this;
}

void FakeGpio::hold_line(const std::string& chip_name, unsigned offset,
                         const std::string& consumer) {
  Line& line = chip(chip_name).lines[offset];
  line.held_by_other = true;
  line.other_consumer = consumer;
}

void FakeGpio::fail_open(const std::string& chip_name, int error) {
  chip(chip_name).open_error = error;
}

void FakeGpio::fail_next_request(const std::string& chip_name, int error) {
  chip(chip_name).next_request_error = error;
}

void FakeGpio::fail_line_operations(const std::string& chip_name, int error) {
  chip(chip_name).line_error = error;
}

void FakeGpio::set_level(const std::string& chip_name, unsigned offset, bool high) {
  chip(chip_name).lines[offset].outside_level = high;
}

void FakeGpio::script_level(const std::string& chip_name, unsigned offset,
                            std::vector<LevelChange> changes) {
  chip(chip_name).lines[offset].script = std::move(changes);
}

bool FakeGpio::level(const std::string& chip_name, unsigned offset) {
  const Line& line = chip(chip_name).lines[offset];
  if (line.output) {
    return line.high;
  }
  bool high = line.outside_level.value_or(line.bias == GpioBias::PullUp);
  for (const LevelChange& change : line.script) {
    if (change.at <= clock_.elapsed()) {
      high = change.high;
    }
  }
  return high;
}

bool FakeGpio::logical(const Chip& chip_state, unsigned offset) {
  return level(chip_state.name, offset) != chip(chip_state.name).lines[offset].active_low;
}

std::vector<std::string> FakeGpio::calls_except_reads() const {
  std::vector<std::string> kept;
  std::copy_if(calls_.begin(), calls_.end(), std::back_inserter(kept),
               [](const std::string& call) { return !call.starts_with("get "); });
  return kept;
}

std::vector<std::string> FakeGpio::chip_paths() {
  std::vector<std::string> paths;
  for (const Chip& chip_state : chips_) {
    paths.push_back("/dev/" + chip_state.name);
  }
  return paths;
}

std::unique_ptr<GpioChip> FakeGpio::open_chip(const std::string& path) {
  log("open " + path);
  for (const Chip& chip_state : chips_) {
    if ("/dev/" + chip_state.name == path) {
      if (chip_state.open_error != 0) {
        fail(chip_state.open_error, "fake open " + path);
      }
      return std::make_unique<FakeChip>(*this, chip_state.name);
    }
  }
  fail(ENOENT, "fake open " + path);
}

FakeGpio::Chip& FakeGpio::chip(const std::string& name) {
  for (Chip& chip_state : chips_) {
    if (chip_state.name == name) {
      return chip_state;
    }
  }
  throw std::logic_error("fake GPIO: no chip " + name);
}

std::string joined(const std::vector<unsigned>& values) {
  std::string text;
  for (const unsigned value : values) {
    text += (text.empty() ? "" : ",") + std::to_string(value);
  }
  return text;
}

std::string joined(const std::vector<GpioBias>& values) {
  std::string text;
  for (const GpioBias bias : values) {
    text += text.empty() ? "" : ",";
    text += bias == GpioBias::PullUp ? "up" : bias == GpioBias::PullDown ? "down" : "as-is";
  }
  return text;
}

std::string joined(const std::vector<bool>& values) {
  std::string text;
  for (const bool value : values) {
    text += text.empty() ? "" : ",";
    text += value ? "1" : "0";
  }
  return text;
}

}  // namespace horizon::drivers::fakes
