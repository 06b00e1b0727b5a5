// The GPIO seam on libgpiod 2.x (Debian 13, Raspberry Pi OS), uAPI v2.
// Not compiled on the development machine (it has 1.6): written from the 2.x
// C++ bindings' headers (gpiodcxx/chip.hpp, request-builder.hpp,
// line-settings.hpp, line-request.hpp).
#if HORIZON_GPIOD_MAJOR == 2

#include <filesystem>
#include <gpiod.hpp>

#include "horizon/drivers/gpio/gpio_port.hpp"

namespace horizon::drivers {

namespace {

gpiod::line::value wire_value(bool active) {
  return active ? gpiod::line::value::ACTIVE : gpiod::line::value::INACTIVE;
}

gpiod::line::bias wire_bias(GpioBias bias) {
  switch (bias) {
    case GpioBias::PullUp:
      return gpiod::line::bias::PULL_UP;
    case GpioBias::PullDown:
      return gpiod::line::bias::PULL_DOWN;
    case GpioBias::AsIs:
      break;
  }
  return gpiod::line::bias::AS_IS;
}

class Libgpiod2LineRequest final : public GpioLineRequest {
 public:
  Libgpiod2LineRequest(gpiod::line_request request, gpiod::line::offsets offsets)
      : request_(std::move(request)), offsets_(std::move(offsets)) {}

  void set_values(const std::vector<bool>& values) override {
    gpiod::line::values wire;
    for (const bool value : values) {
      wire.push_back(wire_value(value));
    }
    request_.set_values(offsets_, wire);
  }

  std::vector<bool> get_values() override {
    std::vector<bool> values;
    for (const gpiod::line::value value : request_.get_values(offsets_)) {
      values.push_back(value == gpiod::line::value::ACTIVE);
    }
    return values;
  }

  void release() override {
    if (request_) {
      request_.release();
    }
  }

 private:
  gpiod::line_request request_;  // releases the lines when destroyed
  gpiod::line::offsets offsets_;
};

// uAPI v2 takes settings per line, so one request covers mixed settings.
gpiod::line_settings line_settings(const GpioLineRequestConfig& config, std::size_t index) {
  gpiod::line_settings settings;
  const bool output = config.direction == GpioDirection::Output;
  settings.set_direction(output ? gpiod::line::direction::OUTPUT : gpiod::line::direction::INPUT);
  settings.set_active_low(config.active_low.at(index));
  settings.set_bias(wire_bias(config.bias.at(index)));
  if (output) {
    settings.set_output_value(wire_value(config.initial_values.at(index)));
  }
  return settings;
}

class Libgpiod2Chip final : public GpioChip {
 public:
  explicit Libgpiod2Chip(const std::string& path) : chip_(std::filesystem::path(path)) {}

  GpioChipInfo info() override {
    const gpiod::chip_info info = chip_.get_info();
    return {info.name(), info.label(), static_cast<unsigned>(info.num_lines())};
  }

  GpioLineInfo line_info(unsigned offset) override {
    const gpiod::line_info info = chip_.get_line_info(offset);
    return {info.used(), info.consumer()};
  }

  std::unique_ptr<GpioLineRequest> request_lines(const GpioLineRequestConfig& config) override {
    gpiod::request_builder builder = chip_.prepare_request();
    builder.set_consumer(config.consumer);
    gpiod::line::offsets offsets;
    for (std::size_t i = 0; i < config.offsets.size(); ++i) {
      builder.add_line_settings(config.offsets[i], line_settings(config, i));
      offsets.push_back(config.offsets[i]);
    }
    return std::make_unique<Libgpiod2LineRequest>(builder.do_request(), std::move(offsets));
  }

 private:
  gpiod::chip chip_;
};

class Libgpiod2Port final : public GpioChipPort {
 public:
  std::vector<std::string> chip_paths() override { return gpiochip_device_paths(); }
  std::unique_ptr<GpioChip> open_chip(const std::string& path) override {
    return std::make_unique<Libgpiod2Chip>(path);
  }
};

}  // namespace

std::unique_ptr<GpioChipPort> make_libgpiod_port() {
  return std::make_unique<Libgpiod2Port>();
}

}  // namespace horizon::drivers

#endif  // HORIZON_GPIOD_MAJOR == 2
