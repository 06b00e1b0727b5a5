#pragma once

// Turning a camera's colour image into the session's greyscale one
// (`horizon import`, docs/formats.md "Importing a dome capture").

#include <opencv2/core.hpp>

#include "horizon/pipeline/io/session.hpp"

namespace horizon::pipeline {

// Rec. 709 (and sRGB) luminance weights, applied to linear R, G, B.
inline constexpr double kLumaR = 0.2126;
inline constexpr double kLumaG = 0.7152;
inline constexpr double kLumaB = 0.0722;

// The response assumed when the user names none: 8-bit images are display
// encoded (JPEG, and nearly every 8-bit PNG or TIFF) and taken as sRGB;
// 16-bit ones are raw conversions and taken as linear.
CameraResponse default_response(int depth);

// A stored value in [0, 1] to linear light, and back (the inverse), under a
// response; the same curves the pipeline linearises with.
double to_linear(double stored, const CameraResponse& response);
double from_linear(double linear, const CameraResponse& response);

// A CV_16UC1 image in the same response as `image`: for colour (OpenCV's BGR
// or BGRA, 8 or 16 bit; alpha ignored) each channel is linearised, the
// luminance Y = 0.2126 R + 0.7152 G + 0.0722 B taken, and Y encoded back with
// the response and rounded to 16 bits. A pixel with any channel at full scale
// is stored at full scale, so the pipeline's saturation rule leaves it out
// (its luminance is unknown). Greyscale images are only widened to 16 bits
// (8-bit v becomes 257 v, the same fraction of full scale).
// Throws std::invalid_argument for other depths or channel counts.
cv::Mat session_luminance(const cv::Mat& image, const CameraResponse& response);

}  // namespace horizon::pipeline
