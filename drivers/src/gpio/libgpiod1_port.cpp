// The GPIO seam on libgpiod 1.x (Debian 12 "bookworm": 1.6), uAPI v1.
#if HORIZON_GPIOD_MAJOR == 1

#include <bitset>
#include <gpiod.hpp>

#include "horizon/drivers/gpio/gpio_port.hpp"

namespace horizon::drivers {

namespace {

// libgpiod 1.x applies one set of flags to a whole bulk request, so lines with
// different flags (polarity, bias) need one bulk request each; the caller sees
// one request.
struct FlagGroup {
  std::bitset<32> flags;
  std::vector<std::size_t> indices;  // into the caller's offsets
  gpiod::line_bulk bulk;
};

std::bitset<32> line_flags(const GpioLineRequestConfig& config, std::size_t index) {
  std::bitset<32> flags;
  if (config.active_low.at(index)) {
    flags |= gpiod::line_request::FLAG_ACTIVE_LOW;
  }
  if (config.bias.at(index) == GpioBias::PullUp) {
    flags |= gpiod::line_request::FLAG_BIAS_PULL_UP;
  }
  if (config.bias.at(index) == GpioBias::PullDown) {
    flags |= gpiod::line_request::FLAG_BIAS_PULL_DOWN;
  }
  return flags;
}

std::vector<FlagGroup> flag_groups(const GpioLineRequestConfig& config) {
  std::vector<FlagGroup> groups;
  for (std::vector<std::size_t>& indices : group_lines_by_settings(config)) {
    groups.push_back({line_flags(config, indices.front()), std::move(indices), {}});
  }
  return groups;
}

class Libgpiod1LineRequest final : public GpioLineRequest {
 public:
  explicit Libgpiod1LineRequest(std::size_t line_count) : line_count_(line_count) {}
  ~Libgpiod1LineRequest() override {
    try {
      release();
    } catch (...) {  // closing the chip releases the lines anyway
    }
  }

  void add(FlagGroup group) { groups_.push_back(std::move(group)); }

  void set_values(const std::vector<bool>& values) override {
    for (const FlagGroup& group : groups_) {
      std::vector<int> wire;
      for (const std::size_t index : group.indices) {
        wire.push_back(values.at(index) ? 1 : 0);
      }
      group.bulk.set_values(wire);
    }
  }

  std::vector<bool> get_values() override {
    std::vector<bool> values(line_count_, false);
    for (const FlagGroup& group : groups_) {
      const std::vector<int> wire = group.bulk.get_values();
      for (std::size_t k = 0; k < group.indices.size(); ++k) {
        values[group.indices[k]] = wire.at(k) != 0;
      }
    }
    return values;
  }

  void release() override {
    for (const FlagGroup& group : groups_) {
      group.bulk.release();
    }
    groups_.clear();
  }

 private:
  std::size_t line_count_;
  std::vector<FlagGroup> groups_;
};

class Libgpiod1Chip final : public GpioChip {
 public:
  explicit Libgpiod1Chip(const std::string& path) : chip_(path, gpiod::chip::OPEN_BY_PATH) {}

  GpioChipInfo info() override { return {chip_.name(), chip_.label(), chip_.num_lines()}; }

  GpioLineInfo line_info(unsigned offset) override {
    const gpiod::line line = chip_.get_line(offset);
    line.update();
    return {line.is_used(), line.consumer()};
  }

  std::unique_ptr<GpioLineRequest> request_lines(const GpioLineRequestConfig& config) override {
    auto request = std::make_unique<Libgpiod1LineRequest>(config.offsets.size());
    for (FlagGroup& group : flag_groups(config)) {
      request_group(group, config);
      request->add(std::move(group));  // released by `request` if a later group fails
    }
    return request;
  }

 private:
  void request_group(FlagGroup& group, const GpioLineRequestConfig& config) const {
    std::vector<unsigned> offsets;
    std::vector<int> initial;  // logical: the kernel applies active-low
    const bool output = config.direction == GpioDirection::Output;
    for (const std::size_t index : group.indices) {
      offsets.push_back(config.offsets[index]);
      if (output) {
        initial.push_back(config.initial_values.at(index) ? 1 : 0);
      }
    }
    gpiod::line_request request;
    request.consumer = config.consumer;
    request.request_type =
        output ? gpiod::line_request::DIRECTION_OUTPUT : gpiod::line_request::DIRECTION_INPUT;
    request.flags = group.flags;
    group.bulk = chip_.get_lines(offsets);
    group.bulk.request(request, initial);
  }

  gpiod::chip chip_;
};

class Libgpiod1Port final : public GpioChipPort {
 public:
  std::vector<std::string> chip_paths() override { return gpiochip_device_paths(); }
  std::unique_ptr<GpioChip> open_chip(const std::string& path) override {
    return std::make_unique<Libgpiod1Chip>(path);
  }
};

}  // namespace

std::unique_ptr<GpioChipPort> make_libgpiod_port() {
  return std::make_unique<Libgpiod1Port>();
}

}  // namespace horizon::drivers

#endif  // HORIZON_GPIOD_MAJOR == 1
