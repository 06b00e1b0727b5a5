#include "horizon/drivers/v4l2/v4l2_device_camera.hpp"

#include <spdlog/spdlog.h>

#include <optional>
#include <sstream>
#include <stdexcept>

#include "controls.hpp"
#include "device.hpp"
#include "format.hpp"
#include "horizon/drivers/hardware_fault.hpp"
#include "horizon/drivers/v4l2/pixel_formats.hpp"
#include "stream.hpp"
#include "timestamp.hpp"

namespace horizon::drivers::v4l2 {

// Runtime state of an open camera; the stream is declared after the device so
// it is torn down (STREAMOFF, munmap) before the device is closed.
struct V4l2Camera::State {
  std::optional<Device> device;
  DeviceIdentity identity;
  std::vector<std::uint32_t> offered;
  std::optional<NegotiatedFormat> format;
  AppliedControls controls;
  double requested_exposure_us = 0.0;
  std::optional<TimestampSource> timestamps;  // known after the first frame
  std::unique_ptr<MmapStream> stream;
};

namespace {

// Gives a dequeued buffer back to the driver when a frame is refused; an error
// then is dropped, since the refusal is the fault worth reporting (and a gone
// device fails the next capture anyway).
class Requeue {
 public:
  Requeue(MmapStream& stream, const v4l2_buffer& buffer) : stream_(stream), buffer_(buffer) {}
  ~Requeue() {
    if (armed_) {
      try {
        stream_.requeue(buffer_);
      } catch (const HardwareFault&) {
      }
    }
  }
  Requeue(const Requeue&) = delete;
  Requeue& operator=(const Requeue&) = delete;
  void now() {
    armed_ = false;
    stream_.requeue(buffer_);
  }

 private:
  MmapStream& stream_;
  v4l2_buffer buffer_;
  bool armed_ = true;
};

void describe_format(std::ostream& text, const NegotiatedFormat& format) {
  text << ": " << fourcc_to_string(format.layout.fourcc) << " " << format.layout.width << "x"
       << format.layout.height;
  if (format.size_adjusted()) {
    text << " (" << format.requested_width << "x" << format.requested_height
         << " requested; the driver set this size)";
  }
}

void describe_controls(std::ostream& text, const AppliedControls& controls,
                       double requested_exposure_us) {
  text << ", manual exposure " << controls.exposure_us << " us";
  if (controls.exposure_us != requested_exposure_us) {
    text << " (" << requested_exposure_us << " us requested; the nearest it can do)";
  }
  if (controls.gain) {
    text << ", gain " << *controls.gain << " (raw V4L2 units)";
  }
  text << (controls.white_balance_locked ? ", white balance locked"
                                         : ", no automatic white balance");
}

}  // namespace

V4l2Camera::V4l2Camera(std::shared_ptr<V4l2Syscalls> calls, std::string device_path,
                       int buffer_count)
    : calls_(std::move(calls)), path_(std::move(device_path)), buffer_count_(buffer_count) {}

V4l2Camera::~V4l2Camera() = default;

void V4l2Camera::open() {
  auto state = std::make_unique<State>();
  state->device.emplace(calls_, path_);
  state->identity = check_capabilities(*state->device);
  state->offered = enumerate_formats(*state->device);
  state_ = std::move(state);
}

void V4l2Camera::configure(const CameraSettings& settings) {
  if (!state_) {
    throw std::logic_error("V4l2Camera::configure before open");
  }
  state_->stream.reset();  // the format cannot change while streaming
  state_->format.reset();
  state_->timestamps.reset();
  Device& device = *state_->device;
  NegotiatedFormat format = negotiate_format(device, state_->offered, settings);
  if (format.size_adjusted()) {
    spdlog::warn("the camera {} cannot deliver {}x{}; its driver set {}x{}", path_, settings.width,
                 settings.height, format.layout.width, format.layout.height);
  }
  state_->controls = lock_manual_controls(device, settings);
  state_->requested_exposure_us = settings.exposure_us;
  state_->stream = std::make_unique<MmapStream>(device, buffer_count_);
  state_->format = format;  // only a camera that streams counts as configured
}

CameraSettings V4l2Camera::settings() const {
  CameraSettings applied;
  if (!state_ || !state_->format) {
    return applied;
  }
  applied.exposure_us = state_->controls.exposure_us;
  applied.gain = state_->controls.gain.value_or(1);
  applied.width = state_->format->layout.width;
  applied.height = state_->format->layout.height;
  applied.pixel_format = fourcc_to_string(state_->format->layout.fourcc);
  return applied;
}

Frame V4l2Camera::capture(std::chrono::milliseconds timeout) {
  if (!state_ || !state_->stream) {
    throw std::logic_error("V4l2Camera::capture before configure");
  }
  const std::optional<v4l2_buffer> buffer =
      state_->stream->dequeue(std::chrono::steady_clock::now() + timeout);
  if (!buffer) {
    throw HardwareFault(FaultCode::FrameTimeout,
                        "the camera " + path_ + " sent no frame within " +
                            std::to_string(timeout.count()) +
                            " ms; check its USB cable and that nothing else uses it");
  }
  const auto dequeued_at = std::chrono::steady_clock::now();
  Requeue requeue(*state_->stream, *buffer);
  GreyImage grey = convert(*buffer);
  requeue.now();
  note_timestamp_source(timestamp_source(buffer->flags));
  Frame frame;
  frame.image = std::move(grey.image);
  frame.metadata.timestamp = exposure_start(*buffer, state_->controls.exposure_us, dequeued_at);
  frame.metadata.exposure_us = state_->controls.exposure_us;
  frame.metadata.gain = state_->controls.gain.value_or(1);
  frame.metadata.saturated_pixels = grey.saturated_pixels;
  frame.metadata.sequence = buffer->sequence;
  return frame;
}

GreyImage V4l2Camera::convert(const v4l2_buffer& buffer) const {
  if ((buffer.flags & V4L2_BUF_FLAG_ERROR) != 0) {
    throw HardwareFault(FaultCode::FrameDropped,
                        "the camera " + path_ +
                            " delivered a corrupted frame; if this repeats, check its USB cable "
                            "and give it a USB port of its own");
  }
  try {
    return convert_to_grey16(state_->stream->data(buffer), state_->format->layout);
  } catch (const ConversionError& error) {
    throw HardwareFault(FaultCode::FrameDropped,
                        "the camera " + path_ + " delivered an unusable frame: " + error.what());
  }
}

void V4l2Camera::note_timestamp_source(TimestampSource source) {
  if (state_->timestamps == source) {
    return;
  }
  if (source == TimestampSource::DequeueTime) {
    spdlog::warn(
        "the camera {} gives no CLOCK_MONOTONIC timestamps; frames are stamped with "
        "the dequeue time minus the exposure, so raise camera.v4l2.frames_to_discard",
        path_);
  }
  state_->timestamps = source;
}

std::string V4l2Camera::describe() const {
  std::ostringstream text;
  text << "V4L2 camera " << path_;
  if (!state_) {
    return text.str() + " (not open)";
  }
  const DeviceIdentity& id = state_->identity;
  text << " (" << id.card << ", driver " << id.driver << ", " << id.bus_info << ")";
  if (!state_->format) {
    return text.str() + "; offers " + format_list(state_->offered);
  }
  describe_format(text, *state_->format);
  describe_controls(text, state_->controls, state_->requested_exposure_us);
  if (state_->timestamps) {
    text << ", timestamps: " << v4l2::describe(*state_->timestamps);
  }
  return text.str();
}

}  // namespace horizon::drivers::v4l2
