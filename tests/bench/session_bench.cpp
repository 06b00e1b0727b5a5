// The whole pipeline (stages 1-7, run_pipeline) on a session folder read once
// into memory, run several times, with each stage's wall time and the
// process's CPU time (both cores' work) per stage. On the shared machine the
// CPU time is the steadier figure: other work stretches wall times, far less
// the CPU time our own threads use. Prints the median of the runs.
// Run: build/default/tests/bench/session_bench SESSION [RUNS]
// Make a session: horizon synth --scene small-objects --size 4000x3000
//   --noise realistic --out /tmp/so12
// Figures and their reading: docs/performance.md.

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "horizon/pipeline/io/session.hpp"
#include "horizon/pipeline/runner.hpp"

namespace {

double process_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

struct StageFigures {
  std::vector<double> wall;
  std::vector<double> cpu;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: session_bench SESSION [RUNS]\n");
    return 2;
  }
  const int runs = argc > 2 ? std::max(1, std::atoi(argv[2])) : 3;
  const horizon::pipeline::Session session = horizon::pipeline::read_session(argv[1]);
  std::vector<std::string> order;
  std::map<std::string, StageFigures> figures;
  for (int run = 0; run < runs; ++run) {
    std::string stage;
    double cpu_at_start = process_cpu_seconds();
    const auto progress = [&](std::string_view next, double) {
      const double now = process_cpu_seconds();
      if (!stage.empty())
        figures[stage].cpu.push_back(now - cpu_at_start);
      stage = std::string(next);
      cpu_at_start = now;
    };
    const double cpu_before = process_cpu_seconds();
    const horizon::pipeline::PipelineResult result =
        horizon::pipeline::run_pipeline(session, {}, progress);
    double wall_total = 0.0;
    for (const auto& timing : result.timings) {
      if (run == 0)
        order.push_back(timing.stage);
      figures[timing.stage].wall.push_back(timing.seconds);
      wall_total += timing.seconds;
    }
    figures["total"].wall.push_back(wall_total);
    figures["total"].cpu.push_back(process_cpu_seconds() - cpu_before);
  }
  order.push_back("total");
  std::printf("%-10s %12s %12s   (median of %d runs)\n", "stage", "wall s", "cpu s", runs);
  for (const std::string& stage : order) {
    const StageFigures& f = figures[stage];
    std::printf("%-10s %12.3f %12.3f\n", stage.c_str(), median(f.wall), median(f.cpu));
  }
  return 0;
}
