#pragma once

// Step 4 of DESIGN.md: shadow masks per corrected image, split into attached
// (n . l <= 0) and cast shadow.
//
// Beyond the paper's single threshold on grey levels, a pixel is compared with
// what its own normal and albedo predict under that lamp: the ratio
// observed / (albedo * n . l) is near 1 where lit and well below 1 in shadow,
// whatever the albedo, so printed dark ink is not taken for shadow. The
// paper's histogram minimisation picks the threshold on that ratio; pixels
// without a normal fall back to the paper's threshold on grey levels.

#include <opencv2/core.hpp>
#include <vector>

#include "horizon/pipeline/normals.hpp"
#include "horizon/pipeline/reference.hpp"
#include "horizon/pipeline/shadow_threshold.hpp"

namespace horizon::pipeline {

// Shadows where the lamp grazes the surface (docs/pipeline.md, "Grazing
// light"; shadow_evidence.hpp).
struct GrazingShadowParams {
  // Each detected shadow grown toward the lamp over the pixels the lamp
  // grazes, up to where the light's path grazes the occluder.
  bool grow_to_terminator = true;
  // Only pixels the lamp grazes: above this n . l a lit pixel's direct light
  // is well above the light in shadow and the per-pixel test decides.
  double max_cosine = 0.35;
  // n . l must keep falling toward the lamp; it may rise by this much (the
  // noise of n . l from a normal error of about 1 degree) before the walk
  // has passed the grazing point.
  double cosine_tolerance = 0.02;
  // A pixel showing more than this multiple of the light in shadow (the
  // image's ambient, in units of its albedo) is lit.
  double max_ambient_multiple = 2.0;
  // The longest growth from one shadow pixel.
  int max_steps_px = 40;
};

struct ShadowParams {
  // Histogram of the ratio observed / predicted, over [0, ratio_range].
  ShadowThresholdParams ratio_histogram{256, 1.0, 2.0, 0.0005, 0.5, 0.5};
  double ratio_range = 2.0;
  // Without a clear shadow mode in the ratio histogram, the threshold lies
  // halfway between the lit and the shadow level (docs/pipeline.md). The
  // shadow level is measured on pixels clearly in shadow (below half the lit
  // level) that face the lamp at n . l of at least `ambient_min_cosine`; with
  // fewer of them than `min_shadow_fraction` of the pixels, the threshold is
  // `fallback_ratio` times the lit level.
  double ambient_min_cosine = 0.3;
  double min_shadow_fraction = 0.0005;
  double fallback_ratio = 0.5;
  // Where the lamp grazes the surface the threshold rises with the ambient's
  // share of a lit pixel, up to this fraction of the lit level.
  double max_grazing_threshold = 0.9;
  // The histogram's threshold is only trusted inside these bounds.
  double min_ratio = 0.2;
  double max_ratio = 0.7;
  // Pixels without a normal: the paper's threshold on the corrected values.
  ShadowThresholdParams grey_histogram;
  // n . l at or below this is attached shadow (with the per-pixel lamp direction).
  double attached_max_cosine = 0.0;
  // Connected cast regions smaller than this many pixels are dropped (noise).
  int min_cast_area_px = 3;
  // Where the lamp grazes the surface: shadows grown toward the grazing point.
  GrazingShadowParams grazing;
};

struct LampShadows {
  double ratio_threshold = 0.0;  // the threshold chosen on the ratio
  bool ratio_from_histogram = false;
  ShadowThreshold ratio_histogram;  // the histogram it was chosen on, for debug output
  double lit_level = 1.0;           // the median ratio
  double ambient = -1.0;            // light in shadow, in units of the albedo; < 0 unknown
  ShadowThreshold grey;             // the paper's threshold, used where there is no normal
  cv::Mat ratio;                    // CV_32FC1 observed / predicted (0 where unknown)
  cv::Mat shadow;                   // CV_8UC1 255 = in shadow (attached or cast)
  cv::Mat attached;                 // CV_8UC1 255 = attached shadow
  cv::Mat cast;                     // CV_8UC1 255 = cast shadow, small regions dropped
  cv::Mat valid;                    // CV_8UC1 255 = the pixel could be classified
};

// `image` was lit by the lamp at `lamp_mm`.
LampShadows detect_shadows(const CorrectedImage& image, const NormalMaps& normals,
                           const cv::Vec3d& lamp_mm, const cv::Matx33d& px_to_mm,
                           const ShadowParams& params = {});

// The same with every pixel's world position given (CV_32FC2, as
// world_positions(px_to_mm, size) gives it), so the lamps share one map
// instead of each taking every pixel through the homography.
LampShadows detect_shadows(const CorrectedImage& image, const NormalMaps& normals,
                           const cv::Vec3d& lamp_mm, const cv::Mat& world_mm,
                           const ShadowParams& params = {});

// Every lamp's shadows at once: `images[k]` lit by the lamp at `lamps_mm[k]`.
// The same results as one call per lamp, with the first pass over the
// pixels shared (each row's normals, albedo and world positions read once
// for all lamps).
std::vector<LampShadows> detect_shadows(const std::vector<CorrectedImage>& images,
                                        const NormalMaps& normals,
                                        const std::vector<cv::Vec3d>& lamps_mm,
                                        const cv::Mat& world_mm, const ShadowParams& params = {});

}  // namespace horizon::pipeline
