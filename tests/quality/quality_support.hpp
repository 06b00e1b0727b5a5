#pragma once

// Measuring the pipeline against the simulated bench's exact answer.

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "horizon/config/rig_config.hpp"
#include "horizon/pipeline/runner.hpp"
#include "horizon/tools/synthetic_session.hpp"
#include "horizon/tools/truth_metrics.hpp"

namespace horizon::quality {

// The rig the quality figures are measured on: the standard sim rig at
// `size`, with the given scene and noise.
tools::SyntheticCapture capture(const std::string& scene, config::NoiseLevel noise, cv::Size size,
                                std::uint64_t seed = 1);

// Shared with `horizon eval` (horizon/tools/truth_metrics.hpp).
using tools::lit_by_at_least;
using tools::normal_errors;
using tools::NormalErrors;
using tools::percentile;

}  // namespace horizon::quality
