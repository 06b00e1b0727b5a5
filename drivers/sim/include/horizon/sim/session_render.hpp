#pragma once

// A whole capture session rendered in memory, in the order a sequencer captures
// it: what `horizon synth` writes, and what tests and `horizon eval` can use
// without touching the disk.

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "horizon/sim/bench.hpp"

namespace horizon::sim {

struct SyntheticSession {
  std::vector<SimLamp> lamps;             // as rendered (true positions, unbalanced intensities)
  std::map<std::string, cv::Mat> white;   // CV_16UC1 by lamp name
  std::map<std::string, cv::Mat> target;  // CV_16UC1 by lamp name
  cv::Mat checkerboard;                   // lit by the first lamp alone
  cv::Mat dark;                           // all lamps off, the target in place
  CheckerboardTarget board;
  Exposure exposure;
  SensorParams sensor;
};

// Called before each image with its name ("white/N", "checkerboard", ...) and
// its 1-based index out of the total.
using SessionProgress = std::function<void(const std::string& image, int index, int total)>;

// White references under each lamp, the checkerboard, the target under each
// lamp and the dark frame, each the first capture of its bench state (so a
// SimCamera capturing in the same order delivers the same frames). Leaves the
// bench with the scene placed and all lamps off.
SyntheticSession render_session(SimBench& bench, const Exposure& exposure,
                                const SensorParams& sensor, std::uint64_t seed,
                                const SessionProgress& progress = {});

}  // namespace horizon::sim
