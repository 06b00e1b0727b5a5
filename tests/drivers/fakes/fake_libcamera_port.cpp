#include "fake_libcamera_port.hpp"

#include <algorithm>
#include <cmath>

#include "horizon/drivers/hardware_fault.hpp"

namespace horizon::drivers::fakes {

namespace {

int bits_of(const std::string& format) {
  if (format == "R10" || format == "R10_CSI2P") {
    return 10;
  }
  if (format == "R12" || format == "R12_CSI2P") {
    return 12;
  }
  if (format == "R16") {
    return 16;
  }
  return 8;
}

bool is_packed(const std::string& format) {
  return format.ends_with("_CSI2P");
}
bool is_words(const std::string& format) {
  return bits_of(format) > 8 && !is_packed(format);
}

int row_bytes(const std::string& format, int width) {
  if (is_words(format)) {
    return 2 * width;
  }
  if (is_packed(format)) {
    return bits_of(format) == 10 ? (width + 3) / 4 * 5 : (width + 1) / 2 * 3;
  }
  return width;
}

void put_code(std::uint8_t* row, int x, unsigned code, const std::string& format) {
  if (is_words(format)) {
    row[2 * x] = static_cast<std::uint8_t>(code & 0xFFU);
    row[2 * x + 1] = static_cast<std::uint8_t>(code >> 8U);
  } else if (is_packed(format) && bits_of(format) == 10) {
    std::uint8_t* group = row + (x / 4) * 5;
    const int i = x % 4;
    group[i] = static_cast<std::uint8_t>(code >> 2U);
    group[4] =
        static_cast<std::uint8_t>((group[4] & ~(0x3U << (2 * i))) | ((code & 0x3U) << (2 * i)));
  } else if (is_packed(format)) {
    std::uint8_t* group = row + (x / 2) * 3;
    const int i = x % 2;
    group[i] = static_cast<std::uint8_t>(code >> 4U);
    group[2] =
        static_cast<std::uint8_t>((group[2] & ~(0xFU << (4 * i))) | ((code & 0xFU) << (4 * i)));
  } else {
    row[x] = static_cast<std::uint8_t>(code);
  }
}

std::string controls_text(const RequestControls& c) {
  return "ae=" + std::to_string(c.ae_enable) + " exposure=" + std::to_string(c.exposure_time_us) +
         " gain=" + std::to_string(c.analogue_gain) +
         " manual_modes=" + std::to_string(c.set_manual_modes) +
         " awb_off=" + std::to_string(c.set_awb_off) +
         " unit_colour_gains=" + std::to_string(c.set_unit_colour_gains);
}

class FakeStillCameraPort final : public StillCameraPort {
 public:
  explicit FakeStillCameraPort(std::shared_ptr<FakeLibcameraState> state)
      : state_(std::move(state)) {}

  std::vector<std::string> camera_ids() override {
    log("camera_ids");
    if (state_->manager_fails) {
      throw HardwareFault(FaultCode::DeviceNotFound,
                          "no camera found by libcamera: it could not start (Permission denied)");
    }
    std::vector<std::string> ids;
    for (const FakeLibcameraSensor& camera : state_->cameras) {
      ids.push_back(camera.id);
    }
    return ids;
  }

  void acquire(const std::string& id) override {
    log("acquire " + id);
    if (state_->busy.contains(id)) {
      throw HardwareFault(FaultCode::DeviceBusy, "libcamera camera '" + id + "' is in use");
    }
    for (const FakeLibcameraSensor& camera : state_->cameras) {
      if (camera.id == id) {
        sensor_ = &camera;
        state_->busy.insert(id);
        return;
      }
    }
    throw HardwareFault(FaultCode::DeviceNotFound, "libcamera has no camera '" + id + "'");
  }

  CameraControlSupport controls() override {
    log("controls");
    return sensor().controls;
  }

  std::optional<StreamOffer> offer(StreamRole role) override {
    log(std::string("offer ") + stream_role_name(role));
    return role == StreamRole::Raw ? sensor().raw : sensor().still;
  }

  AppliedStream configure(const StreamChoice& choice) override {
    log(std::string("configure ") + stream_role_name(choice.role) + " " + choice.pixel_format +
        " " + std::to_string(choice.width) + "x" + std::to_string(choice.height));
    const std::optional<StreamOffer>& offer =
        choice.role == StreamRole::Raw ? sensor().raw : sensor().still;
    AppliedStream applied;
    if (!offer || sensor().rejected_roles.contains(choice.role)) {
      return applied;
    }
    applied.status = ConfigurationStatus::Valid;
    applied.pixel_format = choice.pixel_format;
    const auto& formats = offer->pixel_formats;
    if (std::find(formats.begin(), formats.end(), choice.pixel_format) == formats.end()) {
      applied.pixel_format = offer->default_format;
      applied.status = ConfigurationStatus::Adjusted;
    }
    if (!sensor().forced_format.empty() && sensor().forced_format != choice.pixel_format) {
      applied.pixel_format = sensor().forced_format;
      applied.status = ConfigurationStatus::Adjusted;
    }
    std::pair<int, int> size{offer->default_width, offer->default_height};
    if (choice.width > 0) {
      const std::pair<int, int> asked{choice.width, choice.height};
      const auto& sizes = sensor().sizes;
      if (std::find(sizes.begin(), sizes.end(), asked) != sizes.end()) {
        size = asked;
      } else {
        applied.status = ConfigurationStatus::Adjusted;
      }
    }
    applied.width = size.first;
    applied.height = size.second;
    applied.stride = (row_bytes(applied.pixel_format, applied.width) + 63) / 64 * 64;
    applied.buffer_count = 4;
    applied.full_range = sensor().full_range;
    buffers_.assign(
        4, std::vector<std::uint8_t>(static_cast<std::size_t>(applied.stride * applied.height), 0));
    state_->applied = applied;
    return applied;
  }

  void start(const RequestControls& controls) override {
    log("start " + controls_text(controls));
    state_->start_controls = controls;
    frames_since_start_ = 0;
    started_ = true;
  }

  void queue(int slot, const RequestControls& controls) override {
    log("queue " + std::to_string(slot));
    state_->queued_controls.push_back(controls);
    // A buffer given back to the camera is overwritten: poison it, so a frame
    // read after its slot was queued again shows up in the tests.
    auto& buffer = buffers_.at(static_cast<std::size_t>(slot));
    std::fill(buffer.begin(), buffer.end(), std::uint8_t{0xA5});
    pending_.emplace_back(slot, controls);
  }

  WaitResult wait_completed(std::chrono::milliseconds timeout) override {
    log("wait " + std::to_string(timeout.count()));
    FakeLibcameraEvent event = FakeLibcameraEvent::Normal;
    if (!state_->script.empty()) {
      event = state_->script.front();
      state_->script.pop_front();
    }
    WaitResult result;
    if (event == FakeLibcameraEvent::Timeout || pending_.empty() || !started_) {
      result.kind = WaitResult::Kind::TimedOut;
      return result;
    }
    if (event == FakeLibcameraEvent::Disconnect) {
      result.kind = WaitResult::Kind::Disconnected;
      return result;
    }
    const auto [slot, controls] = pending_.front();
    pending_.pop_front();
    result.kind = WaitResult::Kind::Completed;
    result.request = expose(slot, controls, event);
    return result;
  }

  void stop() override {
    log("stop");
    pending_.clear();
    started_ = false;
  }

  void release() override {
    log("release");
    if (sensor_ != nullptr) {
      state_->busy.erase(sensor_->id);
    }
    sensor_ = nullptr;
    buffers_.clear();
  }

 private:
  const FakeLibcameraSensor& sensor() const {
    if (sensor_ == nullptr) {
      throw std::logic_error("fake libcamera: camera used before acquire");
    }
    return *sensor_;
  }

  void log(std::string call) { state_->calls.push_back(std::move(call)); }

  CompletedRequest expose(int slot, const RequestControls& controls, FakeLibcameraEvent event) {
    const FakeLibcameraSensor& camera = sensor();
    const int frame = frames_since_start_++;
    const bool applied = !camera.ignores_controls && frame >= camera.delay_frames;
    const std::int32_t exposure = applied ? fake_applied_exposure(camera, controls.exposure_time_us)
                                          : camera.default_exposure_us;
    const float gain =
        applied ? fake_applied_gain(camera, controls.analogue_gain) : camera.default_gain;
    const auto readout = state_->first_frame + frame_counter_ * state_->frame_time;
    ++frame_counter_;
    CompletedRequest request;
    request.slot = slot;
    request.sequence = static_cast<std::uint64_t>(frame_counter_ - 1);
    request.completed_at = readout + state_->latency;
    request.metadata.sensor_timestamp_ns =
        std::chrono::duration_cast<std::chrono::nanoseconds>(readout.time_since_epoch()).count();
    request.metadata.exposure_time_us = exposure;
    request.metadata.analogue_gain = gain;
    request.metadata.frame_duration_us = state_->frame_time.count();
    if (event == FakeLibcameraEvent::BufferError) {
      request.outcome = RequestOutcome::BufferError;
    } else if (event == FakeLibcameraEvent::NoExposureMetadata) {
      request.metadata.exposure_time_us.reset();
      request.metadata.analogue_gain.reset();
    } else if (event == FakeLibcameraEvent::NoTimestamp) {
      request.metadata.sensor_timestamp_ns.reset();
    } else if (event == FakeLibcameraEvent::TimestampFromOtherClock) {
      *request.metadata.sensor_timestamp_ns += std::int64_t{3600} * 1'000'000'000;
    }
    render(slot, exposure, gain);
    std::span<const std::uint8_t> plane = buffers_.at(static_cast<std::size_t>(slot));
    if (event == FakeLibcameraEvent::ShortBuffer) {
      plane = plane.first(plane.size() / 2);
    }
    request.first_plane = plane;
    return request;
  }

  // A uniform scene at the sensor's level for this exposure, with one
  // saturated pixel at (0, 0) and one black pixel at (1, 0).
  void render(int slot, std::int32_t exposure, float gain) {
    const AppliedStream& stream = state_->applied;
    const int bits = bits_of(stream.pixel_format);
    const bool limited = !stream.full_range && bits == 8 && !is_mono_raw(stream.pixel_format);
    const unsigned low = limited ? 16U : 0U;
    const unsigned high = limited ? 235U : (1U << bits) - 1U;
    const double level = std::min(1.0, sensor().level * exposure / 20000.0 * gain);
    const auto code = static_cast<unsigned>(std::lround(low + level * (high - low)));
    auto& buffer = buffers_.at(static_cast<std::size_t>(slot));
    std::fill(buffer.begin(), buffer.end(), std::uint8_t{0});
    for (int y = 0; y < stream.height; ++y) {
      std::uint8_t* row = buffer.data() + static_cast<std::size_t>(y) * stream.stride;
      for (int x = 0; x < stream.width; ++x) {
        const bool saturated = x == 0 && y == 0;
        const bool black = x == 1 && y == 0;
        put_code(row, x, saturated ? high : black ? low : code, stream.pixel_format);
      }
    }
  }

  static bool is_mono_raw(const std::string& format) { return format.starts_with("R"); }

  std::shared_ptr<FakeLibcameraState> state_;
  const FakeLibcameraSensor* sensor_ = nullptr;
  std::vector<std::vector<std::uint8_t>> buffers_;
  std::deque<std::pair<int, RequestControls>> pending_;
  bool started_ = false;
  int frames_since_start_ = 0;
  int frame_counter_ = 0;
};

}  // namespace

std::unique_ptr<StillCameraPort> make_fake_port(std::shared_ptr<FakeLibcameraState> state) {
  return std::make_unique<FakeStillCameraPort>(std::move(state));
}

std::int32_t fake_applied_exposure(const FakeLibcameraSensor& sensor, std::int32_t exposure_us) {
  const double lines = std::floor(exposure_us / sensor.line_time_us);
  return static_cast<std::int32_t>(std::lround(lines * sensor.line_time_us));
}

float fake_applied_gain(const FakeLibcameraSensor& sensor, float gain) {
  return static_cast<float>(std::floor(gain / sensor.gain_step) * sensor.gain_step);
}

FakeLibcameraSensor fake_mono_sensor() {
  FakeLibcameraSensor sensor;
  sensor.id = "/base/soc/i2c0mux/i2c@1/imx296@1a";
  sensor.raw = StreamOffer{{"R10_CSI2P", "R10", "R8"}, "R10_CSI2P", 146, 109};
  sensor.still = StreamOffer{{"YUV420", "NV12", "XRGB8888"}, "YUV420", 146, 109};
  sensor.sizes = {{146, 109}, {73, 54}};
  sensor.controls.exposure_time_us = ControlRange{29.0, 15534385.0};
  sensor.controls.analogue_gain = ControlRange{1.0, 16.0};
  sensor.controls.ae_enable = true;
  return sensor;
}

FakeLibcameraSensor fake_colour_sensor() {
  FakeLibcameraSensor sensor;
  sensor.id = "/base/soc/i2c0mux/i2c@1/imx477@1a";
  sensor.raw =
      StreamOffer{{"SRGGB12_CSI2P", "SRGGB12", "SRGGB10_CSI2P"}, "SRGGB12_CSI2P", 406, 304};
  sensor.still = StreamOffer{{"YUV420", "NV12", "XBGR8888"}, "YUV420", 406, 304};
  sensor.sizes = {{406, 304}, {203, 152}, {160, 120}};
  sensor.controls.exposure_time_us = ControlRange{114.0, 694422939.0};
  sensor.controls.analogue_gain = ControlRange{1.0, 22.26};
  sensor.controls.ae_enable = true;
  sensor.controls.awb_enable = true;
  sensor.controls.colour_gains = true;
  return sensor;
}

}  // namespace horizon::drivers::fakes
