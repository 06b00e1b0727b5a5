#pragma once

// The simulated bench: what stands under the camera and which lamps are lit.
// The relays switch the lamps; the operator (or a test standing in for one)
// places the targets; the camera renders whatever the bench holds right now.

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "horizon/sim/renderer.hpp"
#include "horizon/sim/scene.hpp"
#include "horizon/sim/sensor.hpp"

namespace horizon::sim {

enum class Target { None, WhiteReference, Checkerboard, Scene };

const char* target_name(Target target);  // "none", "white-reference", "checkerboard", "scene"

struct BenchParams {
  RenderSetup render;  // camera, lamps (intensities already unbalanced), optics
  Scene scene = preset_scene("small-objects");  // what "place the target" puts down
  CheckerboardTarget checkerboard;
  double white_albedo = 1.0;
};

class SimBench {
 public:
  explicit SimBench(BenchParams params);

  const BenchParams& params() const { return params_; }
  int lamp_count() const { return static_cast<int>(params_.render.lamps.size()); }

  // The operator's side: take whatever is there away and put this down.
  void place(Target target);
  void place_scene(Scene scene);  // a different scene, placed at once
  Target placed() const;
  std::string scene_name() const;  // of the scene "the target" is now

  // The relays' side: a lamp's bulb lit or not (index into params().render.lamps).
  void set_lamp(int lamp, bool lit);
  std::vector<bool> lamps_lit() const;

  // The light reaching the camera now (noise-free, relative units).
  cv::Mat radiance() const;
  // The renderer of a target (built on first use: a few seconds at 1600 x 1200).
  std::shared_ptr<const Renderer> renderer(Target target) const;
  // Builds the renderers of all three targets ahead of the first capture.
  void warm_up() const;
  // Identifies the bench state for the noise: the target and the lit lamps.
  std::uint64_t state_key() const;

 private:
  const Scene& scene_of(Target target) const;

  BenchParams params_;
  Scene white_;
  Scene board_;
  Scene scene_;  // guarded by mutex_: the operator may swap it
  mutable std::mutex mutex_;
  Target placed_ = Target::None;
  std::vector<bool> lit_;
  mutable std::vector<std::shared_ptr<const Renderer>> renderers_;  // per Target
};

// The frame the camera delivers for the bench's current state. The n-th capture
// of the same state (target, lit lamps, exposure, gain) gets its own noise, so a
// run that captures in the same order gets the same images.
ExposedFrame bench_frame(const SimBench& bench, const Exposure& exposure,
                         const SensorParams& sensor, std::uint64_t seed, std::uint64_t nth = 0);

std::uint64_t frame_key(const SimBench& bench, const Exposure& exposure);

}  // namespace horizon::sim
