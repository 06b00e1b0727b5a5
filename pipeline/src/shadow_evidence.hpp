#pragma once

// Cast shadow grown toward the lamp over the pixels the lamp grazes
// (shadows.cpp, after the per-pixel test; docs/pipeline.md, "Grazing light").
//
// Where the lamp grazes the surface (n . l near 0) a lit pixel receives
// little more than a shadowed one, and the normal error is as large as n . l
// itself: on plaster 70 % of the cast pixels the per-pixel test missed had
// n . l < 0.1. Geometry helps there.
//
// Growth to the terminator. Along the light's path a smooth occluder's
// shadow starts where the ray grazes it (n . l = 0), and every pixel between
// that point and a shadowed pixel is in shadow too. Going from a detected
// shadow toward the lamp, n . l falls toward that point and rises again past
// it onto the lit side. So each detected shadow is extended toward the lamp
// while n . l keeps falling (within a tolerance for its noise), the lamp
// still grazes the pixel, and the pixel shows no more light than a shadowed
// pixel gets.

#include <opencv2/core.hpp>

#include "horizon/pipeline/shadows.hpp"
#include "shadow_first_pass.hpp"

namespace horizon::pipeline::detail {

// Adds the grown pixels to `cast` (255). `work` holds the lamp's image,
// normals, world positions and position, as the first pass read them;
// `shadow_seeds` is the detected shadow (cast or attached, non-zero);
// `ambient` the image's light in shadow in units of the albedo
// (LampShadows::ambient): unknown (< 0) grows nothing.
void grow_to_terminator(const Work& work, double ambient, const GrazingShadowParams& params,
                        const cv::Mat& shadow_seeds, cv::Mat& cast);

}  // namespace horizon::pipeline::detail
