#pragma once

// Step 1a of DESIGN.md: stored camera values back to linear radiance, with the
// black level removed and saturated pixels marked.

#include <opencv2/core.hpp>
#include <vector>

#include "horizon/pipeline/io/session.hpp"

namespace horizon::pipeline {

struct LinearisationParams {
  // A stored value at or above this fraction of full scale is taken as clipped:
  // the sensor or the ADC saturated and the value says nothing about radiance.
  double saturation_fraction = 0.99;
};

// Inverse camera response for one normalised stored value in [0, 1].
double response_to_linear(double stored, const CameraResponse& response);

// Linear value (1.0 = full scale) of every stored code of an 8- or 16-bit image
// (CV_8U or CV_16U depth): the response undone, then the black level (a
// pedestal in linear units, as a fraction of full scale) subtracted.
std::vector<float> linearisation_lut(int depth, const SessionCamera& camera);

// The lowest stored code taken as clipped.
int saturation_code(int depth, const LinearisationParams& params);

struct LinearImage {
  cv::Mat value;      // CV_32FC1, linear, 1.0 = full scale
  cv::Mat saturated;  // CV_8UC1, 255 where the stored value was clipped
};

// Converts a stored CV_8UC1 / CV_16UC1 image.
LinearImage linearise(const cv::Mat& stored, const SessionCamera& camera,
                      const LinearisationParams& params = {});

}  // namespace horizon::pipeline
