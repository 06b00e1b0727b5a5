#include "horizon/sim/bench.hpp"

#include <cstring>
#include <stdexcept>

namespace horizon::sim {

namespace {

std::uint64_t hash_text(const std::string& text) {
  std::uint64_t h = 1469598103934665603ULL;  // FNV-1a
  for (const char c : text) {
    h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ULL;
  }
  return h;
}

std::uint64_t bits_of(double value) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &value, sizeof bits);
  return bits;
}

std::size_t index_of(Target target) {
  return static_cast<std::size_t>(target);
}

}  // namespace

const char* target_name(Target target) {
  switch (target) {
    case Target::None:
      return "none";
    case Target::WhiteReference:
      return "white-reference";
    case Target::Checkerboard:
      return "checkerboard";
    case Target::Scene:
      return "scene";
  }
  return "unknown";
}

SimBench::SimBench(BenchParams params)
    : params_(std::move(params)),
      white_(white_reference_scene(params_.white_albedo)),
      board_(checkerboard_scene(params_.checkerboard)),
      scene_(params_.scene),
      lit_(params_.render.lamps.size(), false),
      renderers_(4) {}

void SimBench::place(Target target) {
  const std::lock_guard lock(mutex_);
  placed_ = target;
}

void SimBench::place_scene(Scene scene) {
  const std::lock_guard lock(mutex_);
  scene_ = std::move(scene);
  renderers_[index_of(Target::Scene)].reset();
  placed_ = Target::Scene;
}

std::string SimBench::scene_name() const {
  const std::lock_guard lock(mutex_);
  return scene_.name;
}

Target SimBench::placed() const {
  const std::lock_guard lock(mutex_);
  return placed_;
}

void SimBench::set_lamp(int lamp, bool lit) {
  if (lamp < 0 || lamp >= lamp_count()) {
    throw std::out_of_range("bench has no lamp " + std::to_string(lamp));
  }
  const std::lock_guard lock(mutex_);
  lit_[static_cast<std::size_t>(lamp)] = lit;
}

std::vector<bool> SimBench::lamps_lit() const {
  const std::lock_guard lock(mutex_);
  return lit_;
}

const Scene& SimBench::scene_of(Target target) const {
  switch (target) {
    case Target::WhiteReference:
      return white_;
    case Target::Checkerboard:
      return board_;
    default:
      return scene_;
  }
}

std::shared_ptr<const Renderer> SimBench::renderer(Target target) const {
  // An empty bench shows the bare table: the white reference's matte support.
  const Target shown = target == Target::None ? Target::WhiteReference : target;
  Scene scene;
  {
    const std::lock_guard lock(mutex_);
    if (renderers_[index_of(shown)]) {
      return renderers_[index_of(shown)];
    }
    scene = scene_of(shown);
  }
  // Built without the lock: the relays must not wait seconds for a render.
  auto built = std::make_shared<const Renderer>(scene, params_.render);
  const std::lock_guard lock(mutex_);
  auto& cached = renderers_[index_of(shown)];
  if (!cached) {
    cached = std::move(built);
  }
  return cached;
}

void SimBench::warm_up() const {
  for (const Target target : {Target::WhiteReference, Target::Checkerboard, Target::Scene}) {
    renderer(target);
  }
}

cv::Mat SimBench::radiance() const {
  const Target target = placed();
  const std::vector<bool> lit = lamps_lit();
  return renderer(target)->radiance(lit);
}

std::uint64_t SimBench::state_key() const {
  const std::lock_guard lock(mutex_);
  std::uint64_t key =
      mix_seed(index_of(placed_), placed_ == Target::Scene ? hash_text(scene_.name) : 0);
  for (std::size_t i = 0; i < lit_.size(); ++i) {
    key = mix_seed(key, lit_[i] ? i + 1 : 0);
  }
  return key;
}

std::uint64_t frame_key(const SimBench& bench, const Exposure& exposure) {
  return mix_seed(mix_seed(bench.state_key(), bits_of(exposure.exposure_us)),
                  bits_of(exposure.gain));
}

ExposedFrame bench_frame(const SimBench& bench, const Exposure& exposure,
                         const SensorParams& sensor, std::uint64_t seed, std::uint64_t nth) {
  return expose(bench.radiance(), exposure, sensor, seed,
                mix_seed(frame_key(bench, exposure), nth));
}

}  // namespace horizon::sim
