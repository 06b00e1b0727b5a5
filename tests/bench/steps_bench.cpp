// Pipeline benchmarks, steps 4-8 of DESIGN.md (shadows, ridges, horizon maps,
// relighting), the reference correction and normals of steps 1-3, and the
// whole pipeline, on the simulated bench's small-objects
// scene (realistic noise) at 2, 12 and 24 MP, images in memory. Rendering the
// sessions takes a minute or two before the first figure.
// Run: build/default/tests/bench/steps_bench --benchmark_min_time=1
// Figures and their reading: docs/performance.md.

#include <benchmark/benchmark.h>

#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "frame_sizes.hpp"
#include "horizon/drivers/sim_rig.hpp"
#include "horizon/pipeline/linearise.hpp"
#include "horizon/pipeline/normals.hpp"
#include "horizon/pipeline/reference.hpp"
#include "horizon/pipeline/relight.hpp"
#include "horizon/pipeline/runner.hpp"
#include "horizon/tools/synthetic_session.hpp"

namespace {

using namespace horizon;
using namespace horizon::pipeline;

using horizon::bench::frame_size;

struct Prepared {
  Session session;
  PipelineResult result;  // one run, the input of the per-step benchmarks
  Maps maps;
};

const Prepared& prepared_at(int64_t megapixels, const std::string& scene = "small-objects") {
  static std::map<std::pair<int64_t, std::string>, std::unique_ptr<Prepared>> cache;
  auto& slot = cache[{megapixels, scene}];
  if (!slot) {
    drivers::SimRigOverrides overrides;
    overrides.scene = scene;
    overrides.size = frame_size(megapixels);
    overrides.noise = config::NoiseLevel::Realistic;
    slot = std::make_unique<Prepared>();
    slot->session = tools::synthesize(drivers::default_sim_rig_config(), overrides).session;
    slot->result = run_pipeline(slot->session);
    slot->maps = to_maps(slot->result, slot->session, {}, "");
  }
  return *slot;
}

// The preview relighting the daemon renders after a capture: a novel light.
RelightLight preview_light() {
  RelightLight light;
  light.azimuth_deg = 22.5;
  light.elevation_deg = 30.0;
  return light;
}

void set_pixels(benchmark::State& state, const Prepared& p) {
  const auto pixels = static_cast<int64_t>(p.result.normals.normals.total());
  state.SetItemsProcessed(state.iterations() * pixels);
  state.counters["MP"] = static_cast<double>(pixels) / 1e6;
}

// Stage "reference" of run_pipeline: the dark frame linearised, then the
// eight lamps' images linearised and corrected (eq. 1).
std::vector<CorrectedImage> correct_all_lamps(const Prepared& p) {
  const PipelineResult& r = p.result;
  const SessionImages& images = p.session.images;
  const SessionCamera& camera = p.session.manifest.camera;
  const cv::Mat dark = images.dark.empty() ? cv::Mat() : linearise(images.dark, camera).value;
  std::vector<CorrectedImage> corrected;
  for (size_t k = 0; k < r.lamp_names.size(); ++k) {
    const std::string& lamp = r.lamp_names[k];
    corrected.push_back(correct_with_reference({images.target.at(lamp), images.white.at(lamp)},
                                               dark, camera, r.lamp_positions_mm[k],
                                               r.geometry.px_to_mm));
  }
  return corrected;
}

void BM_ReferenceEightLamps(benchmark::State& state) {
  const Prepared& p = prepared_at(state.range(0));
  for (auto _ : state)
    benchmark::DoNotOptimize(correct_all_lamps(p));
  set_pixels(state, p);
}

// Stage "normals": photometric stereo with the shadowed lamps dropped.
void BM_NormalsEightLamps(benchmark::State& state) {
  const Prepared& p = prepared_at(state.range(0));
  const PipelineResult& r = p.result;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        estimate_normals(r.corrected, r.lamp_positions_mm, r.geometry.px_to_mm));
  }
  set_pixels(state, p);
}

void BM_Shadows(benchmark::State& state) {
  const Prepared& p = prepared_at(state.range(0));
  const PipelineResult& r = p.result;
  for (auto _ : state) {
    for (size_t k = 0; k < r.corrected.size(); ++k) {
      benchmark::DoNotOptimize(
          detect_shadows(r.corrected[k], r.normals, r.lamp_positions_mm[k], r.geometry.px_to_mm));
    }
  }
  set_pixels(state, p);
}

// A surface with thousands of small shadows per lamp (plaster) is where a
// per-region cost shows: shadows and ridges must stay linear in pixels.
void BM_ShadowsAndRidgesPlaster(benchmark::State& state) {
  const Prepared& p = prepared_at(state.range(0), "plaster");
  const PipelineResult& r = p.result;
  for (auto _ : state) {
    for (size_t k = 0; k < r.corrected.size(); ++k) {
      const LampShadows shadows =
          detect_shadows(r.corrected[k], r.normals, r.lamp_positions_mm[k], r.geometry.px_to_mm);
      benchmark::DoNotOptimize(find_ridges(shadows, r.lamp_positions_mm[k], r.geometry.px_to_mm));
    }
  }
  set_pixels(state, p);
}

void BM_Ridges(benchmark::State& state) {
  const Prepared& p = prepared_at(state.range(0));
  const PipelineResult& r = p.result;
  for (auto _ : state) {
    for (size_t k = 0; k < r.shadows.size(); ++k)
      benchmark::DoNotOptimize(
          find_ridges(r.shadows[k], r.lamp_positions_mm[k], r.geometry.px_to_mm));
  }
  set_pixels(state, p);
}

void BM_HorizonMaps(benchmark::State& state) {
  const Prepared& p = prepared_at(state.range(0));
  const PipelineResult& r = p.result;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        horizon_maps(r.shadows, r.ridges, r.lamp_positions_mm, r.geometry.px_to_mm));
  }
  set_pixels(state, p);
}

void BM_Relight(benchmark::State& state) {
  const Prepared& p = prepared_at(state.range(0));
  for (auto _ : state)
    benchmark::DoNotOptimize(relight(p.maps, preview_light()));
  set_pixels(state, p);
}

// Steps 1-8: the pipeline and the preview relighting.
void BM_WholePipeline(benchmark::State& state) {
  const Prepared& p = prepared_at(state.range(0));
  for (auto _ : state) {
    const PipelineResult result = run_pipeline(p.session);
    benchmark::DoNotOptimize(relight(to_maps(result, p.session, {}, ""), preview_light()));
  }
  set_pixels(state, p);
}

#define HORIZON_SIZES Arg(2)->Arg(12)->Arg(24)->Unit(benchmark::kMillisecond)->UseRealTime()
BENCHMARK(BM_ReferenceEightLamps)->HORIZON_SIZES;
BENCHMARK(BM_NormalsEightLamps)->HORIZON_SIZES;
BENCHMARK(BM_Shadows)->HORIZON_SIZES;
BENCHMARK(BM_Ridges)->HORIZON_SIZES;
BENCHMARK(BM_ShadowsAndRidgesPlaster)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_HorizonMaps)->HORIZON_SIZES;
BENCHMARK(BM_Relight)->HORIZON_SIZES;
BENCHMARK(BM_WholePipeline)->HORIZON_SIZES;

}  // namespace

BENCHMARK_MAIN();
