#pragma once

// The sim camera backend: renders the bench's current state through the sensor
// model, honours exposure and gain, takes as long as a real camera (exposure +
// latency) and can be told to fail the way real ones do.

#include <chrono>
#include <map>
#include <memory>
#include <mutex>

#include "horizon/drivers/camera.hpp"
#include "horizon/sim/bench.hpp"
#include "horizon/sim/sensor.hpp"

namespace horizon::sim {

struct SimCameraParams {
  SensorParams sensor = sensor_preset(NoisePreset::Realistic);
  std::uint64_t seed = 1;
  std::chrono::milliseconds latency{30};  // from the end of the exposure to the frame
  bool sleep = true;                      // false: deliver at once (fast tests)
};

class SimCamera final : public drivers::Camera {
 public:
  SimCamera(std::shared_ptr<SimBench> bench, SimCameraParams params);

  void open() override;
  void configure(const drivers::CameraSettings& settings) override;
  drivers::CameraSettings settings() const override;
  drivers::Frame capture(std::chrono::milliseconds timeout) override;
  std::string describe() const override;

  // Faults, each for the next `count` captures: no frame within the timeout
  // (FrameTimeout), a frame lost on the way (FrameDropped), or a frame taken
  // as if the exposure control ran away (saturated, reported in the metadata).
  void inject_timeouts(int count);
  void inject_dropped_frames(int count);
  void inject_overexposure(int count, double factor = 16.0);

 private:
  drivers::Frame render(const drivers::CameraSettings& settings, std::uint64_t sequence);
  void wait_until(std::chrono::steady_clock::time_point when) const;
  static bool take(int& pending);

  std::shared_ptr<SimBench> bench_;
  SimCameraParams params_;
  mutable std::mutex mutex_;
  drivers::CameraSettings settings_;
  bool open_ = false;
  std::uint64_t sequence_ = 0;
  std::map<std::uint64_t, std::uint64_t> captures_of_state_;
  int timeouts_ = 0;
  int drops_ = 0;
  int overexposures_ = 0;
  double overexposure_factor_ = 16.0;
};

}  // namespace horizon::sim
