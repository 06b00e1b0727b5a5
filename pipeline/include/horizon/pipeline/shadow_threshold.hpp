#pragma once

// Step 4 of DESIGN.md, first half: the paper's shadow threshold by histogram
// minimisation. The grey-level histogram of a corrected image is smoothed,
// walked from the dark end, and the threshold put at the first minimum after
// the shadow peak. Shadows are not black (stray light, interreflection), so the
// threshold comes from each image's own histogram, not a constant.

#include <opencv2/core.hpp>
#include <vector>

namespace horizon::pipeline {

struct ShadowThresholdParams {
  int bins = 256;  // over [0, the value at range_percentile]
  // The top of the range: a few specular or clipped pixels must not squeeze
  // the whole histogram into its first bins.
  double range_percentile = 0.995;
  double smoothing_sigma_bins = 2.0;  // Gaussian smoothing of the histogram
  // A shadow peak's bin (after smoothing) must hold at least this fraction of
  // the valid pixels, so noise in a near-empty dark tail is not a peak; and
  // the minimum after it must fall below this fraction of the peak's height.
  // Otherwise the image has no clear shadow mode.
  double min_peak_bin_fraction = 0.0005;
  double max_valley_ratio = 0.5;
  // Without a clear shadow mode: this fraction of the brightest mode's value.
  double fallback_fraction = 0.25;
};

struct ShadowThreshold {
  double value = 0.0;           // pixels below it are shadow
  bool from_histogram = false;  // false: no clear shadow peak, the fallback was used
  int peak_bin = -1;            // the shadow peak, when found
  int valley_bin = -1;          // the minimum after it, when found
  double bin_width = 0.0;
  std::vector<double> smoothed;  // the smoothed histogram, for debug output
};

// `corrected` is CV_32FC1; only pixels where `valid` (CV_8UC1) is non-zero count.
ShadowThreshold histogram_threshold(const cv::Mat& corrected, const cv::Mat& valid,
                                    const ShadowThresholdParams& params = {});

}  // namespace horizon::pipeline
