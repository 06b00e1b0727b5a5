#include "horizon/sim/session_render.hpp"

namespace horizon::sim {

namespace {

struct Capture {
  SimBench& bench;
  const Exposure& exposure;
  const SensorParams& sensor;
  std::uint64_t seed;
  const SessionProgress& progress;
  int index = 0;
  int total = 0;

  // Only `lamp` lit (-1: none), as the lamp guard allows one lamp at a time.
  cv::Mat frame(const std::string& name, int lamp) {
    if (progress) {
      progress(name, ++index, total);
    }
    for (int i = 0; i < bench.lamp_count(); ++i) {
      bench.set_lamp(i, i == lamp);
    }
    return bench_frame(bench, exposure, sensor, seed, 0).image;
  }
};

}  // namespace

SyntheticSession render_session(SimBench& bench, const Exposure& exposure,
                                const SensorParams& sensor, std::uint64_t seed,
                                const SessionProgress& progress) {
  SyntheticSession session;
  session.lamps = bench.params().render.lamps;
  session.board = bench.params().checkerboard;
  session.exposure = exposure;
  session.sensor = sensor;
  const int lamps = bench.lamp_count();
  Capture capture{bench, exposure, sensor, seed, progress, 0, 2 * lamps + 2};
  bench.place(Target::WhiteReference);
  for (int i = 0; i < lamps; ++i) {
    const std::string& name = session.lamps[static_cast<std::size_t>(i)].name;
    session.white[name] = capture.frame("white/" + name, i);
  }
  bench.place(Target::Checkerboard);
  session.checkerboard = capture.frame("checkerboard", 0);
  bench.place(Target::Scene);
  for (int i = 0; i < lamps; ++i) {
    const std::string& name = session.lamps[static_cast<std::size_t>(i)].name;
    session.target[name] = capture.frame("target/" + name, i);
  }
  session.dark = capture.frame("dark", -1);
  return session;
}

}  // namespace horizon::sim
