// The daemon's capture, timed on the sim bench (issue 7, "Speed"): the wall
// time of a capture's images against their physical minimum, and the time from
// the last image to the maps folder against the pipeline alone.
// Run (one capture per repetition, medians):
//   build/default/tests/bench/capture_bench --benchmark_repetitions=5
//     --benchmark_report_aggregates_only=true  (one line)
// Figures and their reading: docs/performance.md.

#include <benchmark/benchmark.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "capture_rig.hpp"
#include "frame_sizes.hpp"
#include "horizon/pipeline/io/maps.hpp"
#include "horizon/pipeline/io/session.hpp"
#include "horizon/pipeline/io/sha256.hpp"
#include "horizon/pipeline/runner.hpp"

namespace {

using namespace horizon;
using Clock = std::chrono::steady_clock;
using Seconds = std::chrono::duration<double>;

// One rig per configuration, calibrated once: the calibration is not timed.
bench::CaptureRig& calibrated_rig(const std::string& key, const bench::CaptureRigOptions& options) {
  static std::map<std::string, std::unique_ptr<bench::CaptureRig>> rigs;
  auto& slot = rigs[key];
  if (!slot) {
    slot = std::make_unique<bench::CaptureRig>(options);
    slot->calibrate();
  }
  return *slot;
}

// The lamps' part of one capture, read from the relay board's log.
struct LampWindow {
  Clock::time_point first_on;
  Clock::time_point last_off;  // the off that followed the last on
  int lamps_switched_on = 0;
};

LampWindow lamp_window(const sim::SimRelayBank& relays, Clock::time_point from) {
  const std::vector<sim::RelaySwitch> log = relays.log();
  LampWindow window;
  std::optional<std::size_t> last_on;
  for (std::size_t i = 0; i < log.size(); ++i) {
    if (log[i].time < from || !log[i].on) {
      continue;
    }
    if (window.lamps_switched_on++ == 0) {
      window.first_on = log[i].time;
    }
    last_on = i;
  }
  if (!last_on) {
    throw std::runtime_error("the capture switched no lamp on");
  }
  for (std::size_t i = *last_on + 1; i < log.size(); ++i) {
    if (log[i].channel == log[*last_on].channel && !log[i].on) {
      window.last_off = log[i].time;
      return window;
    }
  }
  throw std::runtime_error("the last lamp was never switched off");
}

// Wall time of the dark frame and the eight lamps of a capture (from the
// prompt answered to the last lamp off) over their physical minimum: per
// image the settle time and the exposure of every frame taken. Arg: the sim
// camera's latency in ms (end of exposure to frame; a camera's, not ours).
void BM_CaptureWallOverPhysicalMinimum(benchmark::State& state) {
  bench::CaptureRigOptions options;
  options.camera_latency = std::chrono::milliseconds(state.range(0));
  bench::CaptureRig& rig = calibrated_rig("wall/" + std::to_string(state.range(0)), options);
  const daemon::LampCaptureSettings& capture = rig.settings().capture;
  const int frames_per_image = capture.frames_to_average + capture.extra_frames_to_discard;
  const Seconds per_image =
      Seconds(capture.settle) + frames_per_image * Seconds(rig.rig().camera.exposure_us * 1e-6);
  const int lamps = static_cast<int>(bench::CaptureRig::lamp_names().size());
  for (auto _ : state) {
    const Clock::time_point before = Clock::now();
    rig.capture();
    const LampWindow window = lamp_window(rig.relays(), before);
    if (window.lamps_switched_on != lamps) {
      throw std::runtime_error("the capture switched " + std::to_string(window.lamps_switched_on) +
                               " lamps on, not " + std::to_string(lamps));
    }
    const Seconds wall = window.last_off - rig.placed();
    const Seconds minimum = (lamps + 1) * per_image;  // the dark frame and every lamp
    const Seconds lamps_wall = window.last_off - window.first_on;
    const Seconds lamps_minimum = lamps * per_image;
    state.SetIterationTime(wall.count());
    state.counters["wall_s"] = wall.count();
    state.counters["minimum_s"] = minimum.count();
    state.counters["ratio"] = wall / minimum;
    // Over the minimum plus the camera's latency per image (not the sequencer's).
    const Seconds latency = (lamps + 1) * frames_per_image * Seconds(options.camera_latency);
    state.counters["ratio_with_latency"] = wall / (minimum + latency);
    state.counters["lamps_wall_s"] = lamps_wall.count();
    state.counters["lamps_ratio"] = lamps_wall / lamps_minimum;
  }
  state.counters["frames_per_image"] = frames_per_image;
}

// The sequencer's own events of the last capture: when the last image was
// taken, when every image was stored (the pipeline starts), when the maps
// folder was ready (job_done).
struct CaptureEvents {
  std::chrono::system_clock::time_point last_image_taken;
  std::chrono::system_clock::time_point images_stored;
  std::chrono::system_clock::time_point job_done;
};

CaptureEvents capture_events(const daemon::EventBus& events, std::uint64_t after) {
  CaptureEvents found;
  int seen = 0;
  for (const daemon::Event& event : events.wait_after(after, std::chrono::milliseconds(0)).events) {
    const std::string step = event.data.value("step", "");
    if (event.type == "progress" && step == "every image taken") {
      found.last_image_taken = event.time;
      seen |= 1;
    } else if (event.type == "progress" && step == "pipeline: reading the session") {
      found.images_stored = event.time;
      seen |= 2;
    } else if (event.type == "job_done") {
      found.job_done = event.time;
      seen |= 4;
    }
  }
  if (seen != 7) {
    throw std::runtime_error("the capture's events lack the last image, the pipeline or job_done");
  }
  return found;
}

// The pipeline alone on the same session, images in memory: run_pipeline,
// to_maps, write_maps (the daemon also renders and writes a relit preview).
Seconds pipeline_alone(bench::CaptureRig& rig, const std::string& session_id) {
  const pipeline::Session session = pipeline::read_session(rig.store().session_folder(session_id));

  const std::filesystem::path folder = rig.store().session_folder(session_id);
  const std::string sha256 = pipeline::sha256_file(folder / pipeline::kSessionManifestFile);
  const std::filesystem::path out = rig.scratch() / "pipeline-alone";
  std::filesystem::remove_all(out);
  const Clock::time_point start = Clock::now();
  const pipeline::PipelineResult result = pipeline::run_pipeline(session, rig.settings().pipeline);
  const pipeline::Maps maps = pipeline::to_maps(result, session, rig.settings().pipeline, sha256);
  pipeline::write_maps(out, maps);
  return Clock::now() - start;
}

// Time from the last image to the maps folder ready, against the pipeline
// alone on the same session in the same minute. Arg: megapixels (2 or 12).
// The camera sleeps its exposure and latency and the lamps settle 200 ms, as
// on a rig, so the store's PNG writes overlap the next images as they would
// there (a camera delivering at once would pile every write up at the end).
void BM_LastImageToMaps(benchmark::State& state) {
  bench::CaptureRigOptions options;
  options.size = bench::frame_size(state.range(0));
  bench::CaptureRig& rig = calibrated_rig("maps/" + std::to_string(state.range(0)), options);
  for (auto _ : state) {
    const std::uint64_t after = rig.events().last_sequence();
    const std::string id = rig.capture();
    const CaptureEvents events = capture_events(rig.events(), after);
    const Seconds daemon = events.job_done - events.last_image_taken;
    const Seconds stored = events.job_done - events.images_stored;
    const Seconds alone = pipeline_alone(rig, id);
    state.SetIterationTime(daemon.count());
    state.counters["daemon_s"] = daemon.count();
    state.counters["stored_to_maps_s"] = stored.count();
    state.counters["write_backlog_s"] =
        Seconds(events.images_stored - events.last_image_taken).count();
    state.counters["pipeline_alone_s"] = alone.count();
    state.counters["ratio"] = daemon / alone;
    state.counters["ratio_stored"] = stored / alone;
  }
}

}  // namespace

BENCHMARK(BM_CaptureWallOverPhysicalMinimum)
    ->Arg(0)
    ->Arg(30)
    ->Iterations(1)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LastImageToMaps)
    ->Arg(2)
    ->Arg(12)
    ->Iterations(1)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

int main(int argc, char** argv) {
  // The lamp guard logs every switch; the figures are what is wanted here.
  spdlog::set_level(spdlog::level::warn);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) {
    return 1;
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
