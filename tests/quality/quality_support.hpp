#pragma once

// Measuring the pipeline against the simulated bench's exact answer.

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "horizon/config/rig_config.hpp"
#include "horizon/pipeline/runner.hpp"
#include "horizon/tools/synthetic_session.hpp"

namespace horizon::quality {

// The rig the quality figures are measured on: the standard sim rig at
// `size`, with the given scene and noise.
tools::SyntheticCapture capture(const std::string& scene, config::NoiseLevel noise, cv::Size size,
                                std::uint64_t seed = 1);

// 255 where the true surface is lit (neither cast nor attached shadow) by at
// least `lamps` of the eight lamps.
cv::Mat lit_by_at_least(const sim::GroundTruth& truth, int lamps);

struct NormalErrors {
  double median_deg = 0.0;
  double p95_deg = 0.0;
  double albedo_median_relative = 0.0;
  double missing_fraction = 0.0;  // pixels of the mask without an estimated normal
  int pixels = 0;
};

// Angular error of the estimated normals and relative error of the albedo over
// `mask`; a pixel without an estimate counts as 180 degrees.
NormalErrors normal_errors(const pipeline::NormalMaps& estimated, const sim::GroundTruth& truth,
                           const cv::Mat& mask);

double percentile(std::vector<double> values, double fraction);

}  // namespace horizon::quality
