#pragma once

// The surface as a height field (docs/pipeline.md, "The height field"): the
// normals give its shape, the ridges the size of every step the normals miss
// (a wall, a rim), and every shadow a bound. One least-squares fit of
//   - each pixel step's height change to the normals' slope (weight 1 where
//     both normals are trusted, less as their fit's residual grows past the
//     image's typical one, a little where there are none so the gaps fill
//     flat, none across a ridge's edge where a wall may stand);
//   - each ridge's occluding edge (the highest of the lit pixels beside the
//     ridge pixel, toward the lamp) at least `height_mm` above its shadow's
//     far end, wherever that far end lies: on the plane or on a lower
//     object's top;
//   - each pixel of the shadow's run below the ray over that edge, an
//     inequality held where the fit breaks it (an active set, re-found each
//     round), which is what lets a wall stand where the normals smear it.
// A ridge is left out when a lamp under which its edge cast a shadow lit the
// surface past that shadow at a distance that caps the edge far below the
// ridge's height: what keeps a shadow misread on a dark or polished face
// from raising a tower.
// Solved by conjugate gradients preconditioned with the Neumann Poisson solve
// by DCT, started from the same fit at half size: memory and time linear in
// pixels (times log for the transform).

#include <opencv2/core.hpp>
#include <vector>

#include "horizon/pipeline/normals.hpp"
#include "horizon/pipeline/ridges.hpp"
#include "horizon/pipeline/shadows.hpp"

namespace horizon::pipeline {

struct HeightFieldParams {
  // Weight of one ridge's height, and of one shadowed pixel's bound, against
  // one pixel step of the normals' slope.
  double shadow_weight = 1.0;
  // Weight of a pixel step without a trusted normal (flat across it).
  double untrusted_step_weight = 0.01;
  // Solves, each with the bounds the previous one broke; the last one's
  // heights are the result.
  int rounds = 4;
  // Conjugate-gradient steps per solve, at most, and the relative residual
  // that ends a solve.
  int max_iterations = 1000;
  double tolerance = 1e-3;
};

struct HeightField {
  // CV_32FC1 mm on the pixel grid, above the surface the shadows fall on (the
  // median height of the shadows' far ends is 0).
  cv::Mat height_mm;
  int anchors = 0;     // ridge heights fitted
  int denied = 0;      // ridges left out: the lamps' light showed them far too tall
  int bounds = 0;      // shadowed pixels tested against their ray
  int held = 0;        // of those, held below it in the last solve
  int iterations = 0;  // conjugate-gradient steps, all solves
};

// `ridges` of any lamps (their far ends and heights carry what the lamp's
// position meant); `shadows[k]` seen under the lamp at `lamps_mm[k]` (any
// lamps, the ridges' own among them) deny misread ridges; with none, every
// ridge counts. Throws std::invalid_argument on mismatched sizes.
HeightField fit_height_field(const NormalMaps& normals, const std::vector<LampRidges>& ridges,
                             const std::vector<LampShadows>& shadows,
                             const std::vector<cv::Vec3d>& lamps_mm, const cv::Matx33d& px_to_mm,
                             const HeightFieldParams& params = {});

}  // namespace horizon::pipeline
