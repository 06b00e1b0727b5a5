#pragma once

// Step 3 of DESIGN.md: normals and albedo by photometric stereo over the
// corrected images, with every pixel's own direction to every lamp.

#include <opencv2/core.hpp>
#include <vector>

#include "horizon/pipeline/reference.hpp"

namespace horizon::pipeline {

struct NormalParams {
  int min_lamps = 3;  // fewer usable lamps leaves the pixel without a normal
  // Values below this fraction of the pixel's brightest lamp are taken as
  // shadow before any fit (shadows here are stray light and interreflection).
  double shadow_fraction = 0.1;
  // After a fit, a lamp observed below this fraction of what the fit predicts
  // is in (partial) cast shadow: the darkest such lamp is dropped and the fit
  // repeated, as the 1997 method drops its darkest values.
  double shadow_ratio = 0.7;
  // A lamp the fit sees at a grazing angle (n . l below this) is dropped: the
  // Lambertian cosine is clamped at zero there and no longer linear in n.
  double min_cosine = 0.05;
  // Specular highlights (polished metal, a glossy print, a wet glaze): a
  // lamp observed above highlight_ratio of what the other lamps predict, and
  // by more than min_glint_excess of the albedo, says nothing of n . l and is
  // dropped like a shadowed one, before the darkest lamp when it is farther
  // off in units of light (docs/pipeline.md, stage 3). Off by default: on
  // the matte presets interreflection beside objects gives lit lamps such
  // excesses too, and dropping them costs small-objects 0.05 of cast-shadow
  // IoU (quality.md); on a polished coin it is worth 0.24 (0.49 to 0.73).
  bool drop_highlights = false;
  // The reciprocal of shadow_ratio: a lamp departs from Lambert's law at the
  // same distance from its prediction either way.
  double highlight_ratio = 1.0 / 0.7;
  // Where the prediction is small (a lamp near grazing) noise alone makes
  // large ratios: a glint is also this much light above it.
  double min_glint_excess = 0.2;
};

struct NormalMaps {
  cv::Mat normals;     // CV_32FC3 (n_x, n_y, n_z), world frame; (0, 0, 0) where invalid
  cv::Mat albedo;      // CV_32FC1, 1.0 = the white reference; 0 where invalid
  cv::Mat lamps_used;  // CV_8UC1, number of lamps in the final fit
  cv::Mat lamp_bits;   // CV_8UC1, bit k set when lamp k was used
  cv::Mat residual;    // CV_32FC1, RMS of the fit relative to the albedo
  cv::Mat valid;       // CV_8UC1, 255 where a normal was estimated
};

// `images[k]` was lit by the lamp at `lamps_mm[k]`.
NormalMaps estimate_normals(const std::vector<CorrectedImage>& images,
                            const std::vector<cv::Vec3d>& lamps_mm, const cv::Matx33d& px_to_mm,
                            const NormalParams& params = {});

}  // namespace horizon::pipeline
