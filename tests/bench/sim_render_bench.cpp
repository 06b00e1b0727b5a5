// The simulated bench's rendering speed at 1600 x 1200 (docs/performance.md).
// A scene's geometry (rasterising, casting each pixel's ray, exact horizons) is
// computed once per target; each lamp then costs one shadow march per pixel.

#include <benchmark/benchmark.h>

#include "horizon/sim/renderer.hpp"
#include "horizon/sim/sensor.hpp"

namespace {

using namespace horizon::sim;

RenderSetup full_size_setup() {
  RenderSetup setup;
  setup.camera = with_size(setup.camera, 1600, 1200);
  setup.optics.stray_light = 0.02;
  return setup;
}

const Renderer& small_objects() {
  static const Renderer renderer(preset_scene("small-objects"), full_size_setup());
  return renderer;
}

// One frame under one lamp with exact cast shadows, interreflection and
// realistic noise, on a scene whose geometry is already known.
void BM_FrameOneLamp(benchmark::State& state) {
  const Renderer& renderer = small_objects();
  const SimLamp lamp = renderer.setup().lamps[7];
  const SensorParams sensor = sensor_preset(NoisePreset::Realistic);
  std::uint64_t stream = 0;
  for (auto _ : state) {
    const ExposedFrame frame = expose(renderer.render(lamp), Exposure{}, sensor, 1, stream++);
    benchmark::DoNotOptimize(frame.image.data);
  }
  state.SetLabel("small-objects, 1600x1200, lamp NW");
}
BENCHMARK(BM_FrameOneLamp)->Unit(benchmark::kMillisecond)->UseRealTime();

// The per-target set-up: rasterise, cast every pixel's ray, sweep 8 horizons.
void BM_SceneGeometry(benchmark::State& state) {
  const Scene scene = preset_scene("small-objects");
  for (auto _ : state) {
    const Renderer renderer(scene, full_size_setup());
    benchmark::DoNotOptimize(renderer.surface().albedo.data);
  }
}
BENCHMARK(BM_SceneGeometry)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

// Everything from the scene description to the first frame.
void BM_FirstFrameFromScratch(benchmark::State& state) {
  const Scene scene = preset_scene("small-objects");
  for (auto _ : state) {
    const Renderer renderer(scene, full_size_setup());
    const ExposedFrame frame =
        expose(renderer.radiance(7), Exposure{}, sensor_preset(NoisePreset::Realistic), 1, 0);
    benchmark::DoNotOptimize(frame.image.data);
  }
}
BENCHMARK(BM_FirstFrameFromScratch)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
