#pragma once

// Step 8 of DESIGN.md: the surface rendered under any light from its maps.
// The horizon toward the light's azimuth is interpolated between the two
// nearest standard azimuths; a pixel is in cast shadow when the light's
// elevation is below it. Shading is albedo * max(n . l, 0), times the
// visibility, plus an ambient term (docs/pipeline.md, stage 8).

#include <opencv2/core.hpp>

#include "horizon/pipeline/io/maps.hpp"

namespace horizon::pipeline {

struct RelightLight {
  enum class Kind { directional, positional };
  Kind kind = Kind::directional;
  double azimuth_deg = 0.0;     // directional: compass bearing toward the light
  double elevation_deg = 45.0;  // directional: angle above the target plane, in (0, 90]
  cv::Vec3d position_mm;        // positional: world frame, z > 0; every pixel has its own direction
};

struct RelightParams {
  // Width (degrees of elevation) of a linear ramp from shadow to light around
  // the horizon; 0 gives a hard shadow edge.
  double soft_edge_deg = 0.0;
  // Light added everywhere, as a fraction of the albedo (0: shadows are black).
  double ambient = 0.0;
};

struct RelitImage {
  cv::Mat radiance;     // CV_32FC1: albedo * max(n . l, 0) * visibility + ambient * albedo
  cv::Mat visibility;   // CV_32FC1, 1 lit .. 0 in cast shadow (the soft edge in between);
                        // from the horizon alone, so also set where the pixel is attached
  cv::Mat cast_shadow;  // CV_8UC1, 255 where the light's elevation is below the horizon
                        // and the surface faces the light (n . l > 0)
  cv::Mat attached;     // CV_8UC1, 255 where n . l <= 0 or there is no normal
};

// The horizon elevation (degrees) toward a compass azimuth, interpolated
// between the two nearest standard directions of `maps` (all eight needed).
cv::Mat horizon_toward(const Maps& maps, double azimuth_deg);

// Renders the surface. Throws std::invalid_argument when the maps lack a
// standard direction, or the light is below the plane.
RelitImage relight(const Maps& maps, const RelightLight& light, const RelightParams& params = {});

// A relit image is stored with radiance 1 (albedo 1 lit head-on) at this
// fraction of full scale, leaving headroom for brighter albedos.
inline constexpr double kRelitWhiteLevel = 0.8;

// The radiance of a relit image as 16-bit grey (CV_16UC1) at kRelitWhiteLevel,
// rounded to nearest and saturated to [0, 65535]: what `horizon relight` and
// the daemon's preview write.
cv::Mat relit_to_16bit(const cv::Mat& radiance);

}  // namespace horizon::pipeline
