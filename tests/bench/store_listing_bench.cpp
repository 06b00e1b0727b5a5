// GET /sessions' store side: SessionStore::sessions() over a state directory
// of N complete sessions (hard-linked copies of one, each with its own
// session.json), which parses every session.json and stats every image it
// lists (the damaged check, docs/api.md). Figures: docs/reliability.md.
// Run: build/default/tests/bench/store_listing_bench [--benchmark_filter=...]

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>

#include "horizon/daemon/store/session_store.hpp"
#include "horizon/pipeline/io/directions.hpp"

namespace {

namespace fs = std::filesystem;
using namespace horizon;

const cv::Size kFrame{160, 120};

cv::Mat frame(int offset) {
  cv::Mat image(kFrame, CV_16UC1);
  cv::randu(image, offset, offset + 4000);
  return image;
}

// One complete session (and its calibration) made through the store.
std::string make_session(daemon::SessionStore& store) {
  daemon::NewCalibration calibration;
  calibration.frame_size = kFrame;
  const std::string set = store.create_calibration(calibration).id;
  int offset = 1000;
  for (const auto& direction : pipeline::kStandardDirections)
    store.write_calibration_image(set, daemon::ImageSlot::white(direction.name),
                                  frame(offset += 1000));
  store.write_calibration_image(set, daemon::ImageSlot::dark(), frame(1));
  store.write_calibration_image(set, daemon::ImageSlot::checkerboard(), frame(2));
  store.complete_calibration(set, {});
  store.set_current_calibration(set);

  daemon::NewSession request;
  request.frame_size = kFrame;
  for (const auto& direction : pipeline::kStandardDirections)
    request.manifest.lamps.push_back({direction.name, cv::Vec3d(0, 0, 495), {}});
  request.manifest.camera = {{pipeline::Response::Linear, 1.0}, 0.0, 20000, 1.0};
  request.manifest.geometry.checkerboard =
      pipeline::CheckerboardGeometry{pipeline::kDefaultCheckerboardFile, 3, 2, 4.0, ""};
  const std::string id = store.create_session(request).id;
  for (const auto& direction : pipeline::kStandardDirections)
    store.write_session_image(id, daemon::ImageSlot::target(direction.name), frame(offset += 7));
  store.write_session_image(id, daemon::ImageSlot::dark(), frame(3));
  store.complete_session(id);
  return id;
}

// `count` - 1 hard-linked copies of `id`, each with its own session.json.
void copy_session(const fs::path& sessions, const std::string& id, int count) {
  for (int n = 1; n < count; ++n) {
    const std::string copy = "2025-01-01T" + std::to_string(100000 + n) + "-copy";
    fs::copy(sessions / id, sessions / copy,
             fs::copy_options::recursive | fs::copy_options::create_hard_links);
    const fs::path manifest = sessions / copy / "session.json";
    nlohmann::json document = nlohmann::json::parse(std::ifstream(manifest));
    document["id"] = copy;
    fs::remove(manifest);
    std::ofstream(manifest) << document.dump(2);
  }
}

void BM_ListSessions(benchmark::State& state) {
  const fs::path dir =
      fs::temp_directory_path() / ("horizon-store-listing-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  {
    auto store = daemon::SessionStore::open(dir);
    copy_session(dir / "sessions", make_session(*store), static_cast<int>(state.range(0)));
  }
  auto store = daemon::SessionStore::open(dir);
  for (auto _ : state)
    benchmark::DoNotOptimize(store->sessions());
  state.counters["sessions"] = static_cast<double>(state.range(0));
  store.reset();
  fs::remove_all(dir);
}
BENCHMARK(BM_ListSessions)->Arg(10)->Arg(300)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
