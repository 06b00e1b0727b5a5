// Pipeline benchmarks, stages 1-3 (geometry, linearisation and reference
// correction, normals) on in-memory sessions at 2, 12 and 24 MP, and
// the normal-integration baseline (integrate.hpp) at 2 and 12 MP.
// Run: build/default/tests/bench/pipeline_bench --benchmark_min_time=1
// Figures and their reading: docs/performance.md.

#include <benchmark/benchmark.h>

#include <map>
#include <memory>

#include "analytic_bench.hpp"
#include "frame_sizes.hpp"
#include "horizon/pipeline/integrate.hpp"
#include "horizon/pipeline/runner.hpp"

namespace {

using namespace horizon::pipeline;

// The field of view stays 160 mm at every size.
using horizon::bench::frame_size;

const Session& session_at(int64_t megapixels) {
  static std::map<int64_t, std::unique_ptr<Session>> cache;
  auto& slot = cache[megapixels];
  if (!slot) {
    const cv::Size size = frame_size(megapixels);
    slot = std::make_unique<Session>(testing::bump_session(size, 160.0 / size.width, true));
  }
  return *slot;
}

void set_pixels(benchmark::State& state, const Session& session) {
  const auto pixels = static_cast<int64_t>(session.images.target.begin()->second.total());
  state.SetItemsProcessed(state.iterations() * pixels);
  state.counters["MP"] = static_cast<double>(pixels) / 1e6;
}

void BM_Geometry(benchmark::State& state) {
  const Session& session = session_at(state.range(0));
  const auto& board = *session.manifest.geometry.checkerboard;
  for (auto _ : state) {
    benchmark::DoNotOptimize(fit_checkerboard(
        session.images.checkerboard, {board.inner_cols, board.inner_rows, board.square_mm}));
  }
  set_pixels(state, session);
}

void BM_LineariseAndCorrectOneLamp(benchmark::State& state) {
  const Session& session = session_at(state.range(0));
  const PlaneGeometry geometry = explicit_geometry(testing::test_homography(
      session.images.checkerboard.size(), 160.0 / session.images.checkerboard.cols));
  const cv::Vec3d lamp = session.manifest.lamps.front().position_mm;
  for (auto _ : state) {
    const LampImages images{session.images.target.at("N"), session.images.white.at("N")};
    benchmark::DoNotOptimize(correct_with_reference(images, cv::Mat(), session.manifest.camera,
                                                    lamp, geometry.px_to_mm));
  }
  set_pixels(state, session);
}

void BM_Normals(benchmark::State& state) {
  const Session& session = session_at(state.range(0));
  PipelineResult result = run_pipeline(session);
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        estimate_normals(result.corrected, result.lamp_positions_mm, result.geometry.px_to_mm));
  }
  set_pixels(state, session);
}

// Stages 1-3 as run_pipeline runs them (geometry from the checkerboard, the
// eight corrections, normals); steps_bench.cpp times stages 4-8 and the whole.
void BM_Stages1To3(benchmark::State& state) {
  const Session& session = session_at(state.range(0));
  const auto& board = *session.manifest.geometry.checkerboard;
  for (auto _ : state) {
    const PlaneGeometry geometry = fit_checkerboard(
        session.images.checkerboard, {board.inner_cols, board.inner_rows, board.square_mm});
    std::vector<CorrectedImage> corrected;
    std::vector<cv::Vec3d> lamps;
    for (const SessionLamp& lamp : session.manifest.lamps) {
      const LampImages images{session.images.target.at(lamp.name),
                              session.images.white.at(lamp.name)};
      corrected.push_back(correct_with_reference(images, cv::Mat(), session.manifest.camera,
                                                 lamp.position_mm, geometry.px_to_mm));
      lamps.push_back(lamp.position_mm);
    }
    benchmark::DoNotOptimize(estimate_normals(corrected, lamps, geometry.px_to_mm));
  }
  set_pixels(state, session);
}

// The bump scene's exact normals, everywhere trusted, and their integral.
struct IntegrationInput {
  cv::Matx33d px_to_mm;
  cv::Mat normals, valid, height;
};

const IntegrationInput& integration_input(int64_t megapixels) {
  static std::map<int64_t, std::unique_ptr<IntegrationInput>> cache;
  auto& slot = cache[megapixels];
  if (!slot) {
    const cv::Size size = frame_size(megapixels);
    const cv::Matx33d h = testing::test_homography(size, 160.0 / size.width);
    cv::Mat normals = testing::bump_scene(size, h).normals;
    cv::Mat valid(size, CV_8UC1, cv::Scalar(255));
    cv::Mat height = integrate_normals(normals, valid, h);
    slot = std::make_unique<IntegrationInput>(IntegrationInput{h, normals, valid, height});
  }
  return *slot;
}

void set_pixels(benchmark::State& state, const cv::Mat& image) {
  const auto pixels = static_cast<int64_t>(image.total());
  state.SetItemsProcessed(state.iterations() * pixels);
  state.counters["MP"] = static_cast<double>(pixels) / 1e6;
}

void BM_IntegrateNormals(benchmark::State& state) {
  const IntegrationInput& input = integration_input(state.range(0));
  for (auto _ : state)
    benchmark::DoNotOptimize(integrate_normals(input.normals, input.valid, input.px_to_mm));
  set_pixels(state, input.normals);
}

// All eight directions.
void BM_HorizonsFromHeights(benchmark::State& state) {
  const IntegrationInput& input = integration_input(state.range(0));
  for (auto _ : state)
    benchmark::DoNotOptimize(horizons_from_heights(input.height, input.px_to_mm));
  set_pixels(state, input.height);
}

#define HORIZON_SIZES Arg(2)->Arg(12)->Arg(24)->Unit(benchmark::kMillisecond)->UseRealTime()
BENCHMARK(BM_Geometry)->HORIZON_SIZES;
BENCHMARK(BM_LineariseAndCorrectOneLamp)->HORIZON_SIZES;
BENCHMARK(BM_Normals)->HORIZON_SIZES;
BENCHMARK(BM_Stages1To3)->HORIZON_SIZES;
#define HORIZON_BASELINE_SIZES Arg(2)->Arg(12)->Unit(benchmark::kMillisecond)->UseRealTime()
BENCHMARK(BM_IntegrateNormals)->HORIZON_BASELINE_SIZES;
BENCHMARK(BM_HorizonsFromHeights)->HORIZON_BASELINE_SIZES;

}  // namespace

BENCHMARK_MAIN();
