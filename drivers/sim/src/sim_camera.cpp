#include "horizon/sim/sim_camera.hpp"

#include <stdexcept>
#include <thread>

#include "horizon/drivers/hardware_fault.hpp"

namespace horizon::sim {

namespace {

using drivers::FaultCode;
using drivers::HardwareFault;
using Clock = std::chrono::steady_clock;

std::chrono::microseconds exposure_time(const drivers::CameraSettings& settings) {
  return std::chrono::microseconds(static_cast<long long>(settings.exposure_us));
}

}  // namespace

SimCamera::SimCamera(std::shared_ptr<SimBench> bench, SimCameraParams params)
    : bench_(std::move(bench)), params_(params) {
  if (!bench_) {
    throw std::invalid_argument("a sim camera needs a bench to look at");
  }
  const PinholeCamera& camera = bench_->params().render.camera;
  settings_.width = camera.width;
  settings_.height = camera.height;
}

void SimCamera::open() {
  const std::lock_guard lock(mutex_);
  open_ = true;
}

void SimCamera::configure(const drivers::CameraSettings& settings) {
  const PinholeCamera& camera = bench_->params().render.camera;
  const bool size_ok = (settings.width == 0 || settings.width == camera.width) &&
                       (settings.height == 0 || settings.height == camera.height);
  if (!size_ok) {
    throw HardwareFault(FaultCode::Unsupported, "the sim camera renders " +
                                                    std::to_string(camera.width) + "x" +
                                                    std::to_string(camera.height) +
                                                    " only; set that size in the rig config");
  }
  if (settings.exposure_us <= 0.0 || settings.gain <= 0.0) {
    throw std::invalid_argument("exposure and gain must be positive");
  }
  const std::lock_guard lock(mutex_);
  settings_ = {settings.exposure_us, settings.gain, camera.width, camera.height, "Y16 "};
}

drivers::CameraSettings SimCamera::settings() const {
  const std::lock_guard lock(mutex_);
  return settings_;
}

bool SimCamera::take(int& pending) {
  if (pending <= 0) {
    return false;
  }
  --pending;
  return true;
}

void SimCamera::wait_until(Clock::time_point when) const {
  if (params_.sleep) {
    std::this_thread::sleep_until(when);
  }
}

drivers::Frame SimCamera::capture(std::chrono::milliseconds timeout) {
  const Clock::time_point start = Clock::now();
  std::unique_lock lock(mutex_);
  if (!open_) {
    throw std::logic_error("SimCamera::capture before open()");
  }
  const drivers::CameraSettings settings = settings_;
  const std::uint64_t sequence = sequence_++;
  const bool times_out = take(timeouts_) || exposure_time(settings) + params_.latency > timeout;
  const bool dropped = take(drops_);
  lock.unlock();
  if (times_out) {
    wait_until(start + timeout);
    throw HardwareFault(FaultCode::FrameTimeout, "the camera sent no frame within " +
                                                     std::to_string(timeout.count()) +
                                                     " ms; check its cable and trigger");
  }
  drivers::Frame frame = render(settings, sequence);
  wait_until(start + exposure_time(settings) + params_.latency);
  if (dropped) {
    throw HardwareFault(FaultCode::FrameDropped, "the camera dropped a frame; capture it again");
  }
  frame.metadata.timestamp = start;
  return frame;
}

drivers::Frame SimCamera::render(const drivers::CameraSettings& settings, std::uint64_t sequence) {
  Exposure exposure{settings.exposure_us, settings.gain};
  std::uint64_t nth = 0;
  {
    const std::lock_guard lock(mutex_);
    nth = captures_of_state_[frame_key(*bench_, exposure)]++;
    if (take(overexposures_)) {
      exposure.gain *= overexposure_factor_;
    }
  }
  const ExposedFrame exposed = bench_frame(*bench_, exposure, params_.sensor, params_.seed, nth);
  drivers::Frame frame;
  frame.image = exposed.image;
  frame.metadata.exposure_us = exposure.exposure_us;
  frame.metadata.gain = exposure.gain;
  frame.metadata.saturated_pixels = exposed.saturated_pixels;
  frame.metadata.sequence = sequence;
  return frame;
}

std::string SimCamera::describe() const {
  const PinholeCamera& camera = bench_->params().render.camera;
  return "sim camera " + std::to_string(camera.width) + "x" + std::to_string(camera.height) +
         " (scene " + bench_->scene_name() + ")";
}

void SimCamera::inject_timeouts(int count) {
  const std::lock_guard lock(mutex_);
  timeouts_ += count;
}

void SimCamera::inject_dropped_frames(int count) {
  const std::lock_guard lock(mutex_);
  drops_ += count;
}

void SimCamera::inject_overexposure(int count, double factor) {
  const std::lock_guard lock(mutex_);
  overexposures_ += count;
  overexposure_factor_ = factor;
}

}  // namespace horizon::sim
