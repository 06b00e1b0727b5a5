#include "horizon/drivers/libcamera/libcamera_still_camera.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "horizon/drivers/libcamera/frame_conversion.hpp"

namespace horizon::drivers {

namespace {

using std::chrono::steady_clock;

// Mono raw first: it is linear and untouched by the ISP. Deeper first; at one
// depth the unpacked layout first, as it needs no unpacking.
constexpr std::array kRawPreference{"R16", "R12", "R12_CSI2P", "R10", "R10_CSI2P", "R8"};
constexpr std::array kStillPreference{"YUV420", "NV12", "YVU420", "NV21"};

template <std::size_t N>
std::optional<std::string> first_offered(const std::array<const char*, N>& preference,
                                         const std::optional<StreamOffer>& offer) {
  if (!offer) {
    return std::nullopt;
  }
  for (const char* format : preference) {
    const auto& offered = offer->pixel_formats;
    if (std::find(offered.begin(), offered.end(), format) != offered.end()) {
      return format;
    }
  }
  return std::nullopt;
}

bool offers(const std::optional<StreamOffer>& offer, const std::string& format) {
  return offer && std::find(offer->pixel_formats.begin(), offer->pixel_formats.end(), format) !=
                      offer->pixel_formats.end();
}

std::string joined(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& item : items) {
    out += (out.empty() ? "'" : ", '") + item + "'";
  }
  return out.empty() ? "none" : out;
}

std::string formats_of(const std::optional<StreamOffer>& offer) {
  return offer ? joined(offer->pixel_formats) : "none";
}

std::string size_text(int width, int height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

std::string number(double value) {
  std::string text = std::to_string(value);
  text.erase(text.find_last_not_of('0') + 1);
  if (!text.empty() && text.back() == '.') {
    text.pop_back();
  }
  return text;
}

// The start of the frame's exposure on steady_clock (CLOCK_MONOTONIC on Linux).
// libcamera documents SensorTimestamp as the first row's exposure start, but
// Raspberry Pi's pipeline stamps the frame-start of readout, an exposure time
// later (picamera2 issue 821); subtracting the exposure gives a start that is
// never later than the true one, so a frame is only taken as fresh when it is.
steady_clock::time_point exposure_start(const CompletedRequest& request) {
  const auto exposure = std::chrono::microseconds(*request.metadata.exposure_time_us);
  if (request.metadata.sensor_timestamp_ns) {
    const steady_clock::time_point stamped{std::chrono::duration_cast<steady_clock::duration>(
        std::chrono::nanoseconds(*request.metadata.sensor_timestamp_ns))};
    // A stamp after the completion is from another clock (CLOCK_BOOTTIME after
    // a suspend, as the docs of newer versions say): not to be trusted.
    if (stamped - exposure <= request.completed_at) {
      return stamped - exposure;
    }
  }
  const auto frame = request.metadata.frame_duration_us
                         ? std::chrono::microseconds(*request.metadata.frame_duration_us)
                         : exposure;
  return request.completed_at - exposure - frame;
}

}  // namespace

const char* stream_role_name(StreamRole role) {
  return role == StreamRole::Raw ? "Raw" : "StillCapture";
}

LibcameraCamera::LibcameraCamera(config::LibcameraCamera params,
                                 std::unique_ptr<StillCameraPort> port,
                                 LibcameraVerification verification)
    : params_(std::move(params)), port_(std::move(port)), verification_(verification) {
  if (!port_) {
    throw std::invalid_argument("LibcameraCamera needs a port");
  }
}

LibcameraCamera::~LibcameraCamera() {
  close();
}

void LibcameraCamera::open() {
  close();
  closed_by_fault_.reset();
  try {
    const std::string id = pick_camera(port_->camera_ids());
    port_->acquire(id);
    acquired_ = true;
    camera_id_ = id;
    support_ = port_->controls();
    if (!support_.exposure_time_us || !support_.analogue_gain ||
        !(support_.ae_enable || support_.exposure_time_mode)) {
      throw HardwareFault(FaultCode::Unsupported,
                          "libcamera camera '" + id +
                              "' cannot fix its exposure and gain (it lacks the ExposureTime, "
                              "AnalogueGain or AeEnable control); photometry needs them locked");
    }
  } catch (const HardwareFault&) {
    close();
    throw;
  }
}

std::string LibcameraCamera::pick_camera(const std::vector<std::string>& ids) const {
  if (ids.empty()) {
    throw HardwareFault(
        FaultCode::DeviceNotFound,
        "no camera found by libcamera; check the ribbon cable and that the camera is enabled");
  }
  if (!params_.camera_id.empty()) {
    if (std::find(ids.begin(), ids.end(), params_.camera_id) == ids.end()) {
      throw HardwareFault(FaultCode::DeviceNotFound, "libcamera has no camera '" +
                                                         params_.camera_id +
                                                         "'; the cameras it found: " + joined(ids));
    }
    return params_.camera_id;
  }
  if (ids.size() > 1) {
    throw HardwareFault(FaultCode::DeviceNotFound,
                        "libcamera found " + std::to_string(ids.size()) +
                            " cameras and the config names none; set camera_id to one of " +
                            joined(ids));
  }
  return ids.front();
}

void LibcameraCamera::configure(const CameraSettings& settings) {
  if (!acquired_) {
    throw std::logic_error("LibcameraCamera::configure before open");
  }
  try {
    if (streaming_) {
      port_->stop();
      streaming_ = false;
    }
    apply_stream(candidate_streams(settings), settings);
    support_ = port_->controls();  // ranges may depend on the sensor mode chosen
    check_ranges(settings);
    controls_ = controls_for(settings);
    start_streaming();
  } catch (const HardwareFault& fault) {
    closed_by_fault_ = fault.what();
    close();
    throw;
  }
}

std::vector<StreamChoice> LibcameraCamera::candidate_streams(const CameraSettings& settings) {
  const std::optional<StreamOffer> raw = port_->offer(StreamRole::Raw);
  const std::optional<StreamOffer> still = port_->offer(StreamRole::StillCapture);
  const auto choice = [&](StreamRole role, const std::string& format) {
    return StreamChoice{role, format, settings.width, settings.height};
  };
  std::vector<StreamChoice> candidates;
  if (!settings.pixel_format.empty()) {
    if (is_supported_grey_format(settings.pixel_format)) {
      if (offers(raw, settings.pixel_format)) {
        candidates.push_back(choice(StreamRole::Raw, settings.pixel_format));
      }
      if (offers(still, settings.pixel_format)) {
        candidates.push_back(choice(StreamRole::StillCapture, settings.pixel_format));
      }
    }
    if (candidates.empty()) {
      throw HardwareFault(FaultCode::Unsupported, "libcamera camera '" + camera_id_ +
                                                      "' cannot deliver " + settings.pixel_format +
                                                      " as grey; it offers raw " + formats_of(raw) +
                                                      " and still " + formats_of(still));
    }
    return candidates;
  }
  if (const auto format = first_offered(kRawPreference, raw)) {
    candidates.push_back(choice(StreamRole::Raw, *format));
  }
  if (const auto luma = first_offered(kStillPreference, still)) {
    candidates.push_back(choice(StreamRole::StillCapture, *luma));
  }
  if (candidates.empty()) {
    throw HardwareFault(FaultCode::Unsupported,
                        "libcamera camera '" + camera_id_ +
                            "' offers no grey format this backend reads (raw " + formats_of(raw) +
                            ", still " + formats_of(still) +
                            "); it supports mono raw R8-R16 and the luma of YUV420/NV12");
  }
  return candidates;
}

// Configures the first candidate the camera accepts in a grey format: some
// pipelines refuse a raw stream on its own, and then the luma will do.
void LibcameraCamera::apply_stream(const std::vector<StreamChoice>& candidates,
                                   const CameraSettings& settings) {
  std::string refusals;
  for (const StreamChoice& choice : candidates) {
    const AppliedStream applied = port_->configure(choice);
    const std::string asked = std::string(stream_role_name(choice.role)) + " " +
                              choice.pixel_format + " " + size_text(choice.width, choice.height);
    if (applied.status == ConfigurationStatus::Invalid) {
      refusals += (refusals.empty() ? "" : "; ") + asked + " refused";
      continue;
    }
    if (!is_supported_grey_format(applied.pixel_format)) {
      refusals += (refusals.empty() ? "" : "; ") + asked + " changed to " + applied.pixel_format;
      continue;
    }
    if (applied.status == ConfigurationStatus::Adjusted) {
      spdlog::warn("libcamera camera '{}' adjusted the configuration {} to {} {}", camera_id_,
                   asked, applied.pixel_format, size_text(applied.width, applied.height));
    }
    stream_ = applied;
    settings_ = settings;
    settings_.width = applied.width;
    settings_.height = applied.height;
    settings_.pixel_format = applied.pixel_format;
    return;
  }
  throw HardwareFault(
      FaultCode::Unsupported,
      "libcamera camera '" + camera_id_ + "' accepts no grey configuration (" + refusals + ")");
}

void LibcameraCamera::check_ranges(const CameraSettings& settings) const {
  if (!support_.exposure_time_us || !support_.analogue_gain) {
    throw HardwareFault(FaultCode::Unsupported, "libcamera camera '" + camera_id_ +
                                                    "' no longer lists ExposureTime and "
                                                    "AnalogueGain after configuration");
  }
  const ControlRange exposure = *support_.exposure_time_us;
  const ControlRange gain = *support_.analogue_gain;
  // A maximum of 0 means the pipeline gives no bound.
  const auto outside = [](double value, const ControlRange& range) {
    return value < range.min || (range.max > 0.0 && value > range.max);
  };
  if (settings.exposure_us < 1.0 || outside(settings.exposure_us, exposure)) {
    throw HardwareFault(FaultCode::Unsupported,
                        "libcamera camera '" + camera_id_ + "' takes exposures of " +
                            number(exposure.min) + " to " + number(exposure.max) +
                            " us; the config asks for " + number(settings.exposure_us) + " us");
  }
  if (outside(settings.gain, gain)) {
    throw HardwareFault(FaultCode::Unsupported,
                        "libcamera camera '" + camera_id_ + "' takes analogue gains of " +
                            number(gain.min) + " to " + number(gain.max) +
                            "; the config asks for " + number(settings.gain));
  }
}

RequestControls LibcameraCamera::controls_for(const CameraSettings& settings) const {
  RequestControls controls;
  controls.ae_enable = false;
  controls.exposure_time_us = static_cast<std::int32_t>(std::lround(settings.exposure_us));
  controls.analogue_gain = static_cast<float>(settings.gain);
  controls.set_manual_modes = support_.exposure_time_mode || support_.analogue_gain_mode;
  // Automatic white balance would change the weights of the luma between
  // lamps; fixed unit gains keep them the same in every session.
  controls.set_awb_off = support_.awb_enable;
  controls.set_unit_colour_gains = support_.colour_gains;
  return controls;
}

void LibcameraCamera::start_streaming() {
  port_->start(controls_);
  streaming_ = true;
  for (int slot = 0; slot < stream_.buffer_count; ++slot) {
    port_->queue(slot, controls_);
  }
}

Frame LibcameraCamera::capture(std::chrono::milliseconds timeout) {
  if (closed_by_fault_) {
    throw HardwareFault(FaultCode::IoError, "libcamera camera '" + camera_id_ +
                                                "' was closed after an earlier fault (" +
                                                *closed_by_fault_ +
                                                "); open and configure it again");
  }
  if (!streaming_) {
    throw std::logic_error("LibcameraCamera::capture before configure");
  }
  try {
    return capture_settled(timeout);
  } catch (const HardwareFault& fault) {
    closed_by_fault_ = fault.what();
    close();
    throw;
  }
}

Frame LibcameraCamera::capture_settled(std::chrono::milliseconds timeout) {
  for (int unsettled = 0;; ++unsettled) {
    const CompletedRequest request = next_request(timeout);
    const CompletedMetadata& metadata = request.metadata;
    if (!metadata.exposure_time_us || !metadata.analogue_gain) {
      throw HardwareFault(FaultCode::Unsupported,
                          "libcamera camera '" + camera_id_ +
                              "' reports no ExposureTime and AnalogueGain in its frames' "
                              "metadata, so the exposure cannot be verified");
    }
    if (settled(metadata)) {
      Frame frame = to_frame(request);
      port_->queue(request.slot, controls_);
      return frame;
    }
    port_->queue(request.slot, controls_);
    if (unsettled + 1 > verification_.max_unsettled_frames) {
      throw HardwareFault(
          FaultCode::ReadBackMismatch,
          "libcamera camera '" + camera_id_ + "' still applies an exposure of " +
              std::to_string(*metadata.exposure_time_us) + " us at gain " +
              number(*metadata.analogue_gain) + " after " + std::to_string(unsettled + 1) +
              " frames, not the " + std::to_string(controls_.exposure_time_us) + " us at gain " +
              number(controls_.analogue_gain) +
              " asked for; check that the exposure fits the sensor's frame time and that no "
              "other program controls the camera");
    }
  }
}

CompletedRequest LibcameraCamera::next_request(std::chrono::milliseconds timeout) {
  for (int broken = 0;; ++broken) {
    WaitResult result = port_->wait_completed(timeout);
    if (result.kind == WaitResult::Kind::TimedOut) {
      throw HardwareFault(FaultCode::FrameTimeout,
                          "no frame from libcamera camera '" + camera_id_ + "' within " +
                              std::to_string(timeout.count()) +
                              " ms; check the ribbon cable and that no other program uses it");
    }
    if (result.kind == WaitResult::Kind::Disconnected || !result.request) {
      throw HardwareFault(FaultCode::DeviceGone,
                          "libcamera camera '" + camera_id_ + "' disconnected; check its cable");
    }
    if (result.request->outcome == RequestOutcome::Complete) {
      return std::move(*result.request);
    }
    port_->queue(result.request->slot, controls_);
    if (broken + 1 > verification_.max_unsettled_frames) {
      throw HardwareFault(FaultCode::FrameDropped,
                          "libcamera camera '" + camera_id_ + "' returned " +
                              std::to_string(broken + 1) +
                              " failed or cancelled frames in a row; check the cable and power");
    }
  }
}

bool LibcameraCamera::settled(const CompletedMetadata& metadata) const {
  const double asked_exposure = controls_.exposure_time_us;
  const double exposure_tolerance = std::max(verification_.exposure_relative * asked_exposure,
                                             verification_.exposure_absolute_us);
  const double asked_gain = controls_.analogue_gain;
  return std::abs(*metadata.exposure_time_us - asked_exposure) <= exposure_tolerance &&
         std::abs(*metadata.analogue_gain - asked_gain) <= verification_.gain_relative * asked_gain;
}

Frame LibcameraCamera::to_frame(const CompletedRequest& request) const {
  Frame frame;
  frame.image = convert_to_grey16(request.first_plane, stream_, camera_id_);
  frame.metadata.timestamp = exposure_start(request);
  frame.metadata.exposure_us = *request.metadata.exposure_time_us;
  frame.metadata.gain = *request.metadata.analogue_gain;
  frame.metadata.saturated_pixels = count_saturated(frame.image);
  frame.metadata.sequence = request.sequence;
  return frame;
}

std::string LibcameraCamera::describe() const {
  if (!acquired_) {
    return "libcamera camera" + (params_.camera_id.empty() ? "" : " '" + params_.camera_id + "'") +
           " (not open)";
  }
  std::string text = "libcamera camera '" + camera_id_ + "'";
  if (streaming_) {
    text += " (" + stream_.pixel_format + " " + size_text(stream_.width, stream_.height) + ")";
  }
  return text;
}

void LibcameraCamera::close() noexcept {
  try {
    if (streaming_) {
      streaming_ = false;
      port_->stop();
    }
  } catch (const std::exception& error) {
    spdlog::warn("stopping libcamera camera '{}' failed: {}", camera_id_, error.what());
  }
  try {
    if (acquired_) {
      acquired_ = false;
      port_->release();
    }
  } catch (const std::exception& error) {
    spdlog::warn("releasing libcamera camera '{}' failed: {}", camera_id_, error.what());
  }
}

}  // namespace horizon::drivers
