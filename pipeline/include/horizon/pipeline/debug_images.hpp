#pragma once

// What `horizon process --debug` writes to the maps folder's debug/: per lamp,
// the threshold, the shadow mask, the cast/attached labels and the ridges with
// their heights as colour, as images a person can look at, and a summary.

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "horizon/pipeline/runner.hpp"

namespace horizon::pipeline {

struct DebugImage {
  std::string file;  // relative to debug/, e.g. "N-labels.png"
  cv::Mat image;     // CV_8UC1 or CV_8UC3 (BGR)
};

// Per lamp: <L>-threshold.png (the ratio histogram, the threshold in red),
// <L>-shadow.png (255 = shadow), <L>-labels.png (the image in grey, cast
// shadow red, attached blue) and <L>-ridges.png (ridge pixels coloured by
// height, blue low to red at the highest ridge of the session).
std::vector<DebugImage> debug_images(const PipelineResult& result);

// Thresholds, ridge counts and the ridge colour scale, per lamp.
nlohmann::json debug_summary(const PipelineResult& result);

}  // namespace horizon::pipeline
