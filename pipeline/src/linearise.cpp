#include "horizon/pipeline/linearise.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "horizon/pipeline/io/luminance.hpp"

namespace horizon::pipeline {
namespace {

double full_scale(int depth) {
  if (depth == CV_8U)
    return 255.0;
  if (depth == CV_16U)
    return 65535.0;
  throw std::invalid_argument("stored images must be 8- or 16-bit greyscale");
}

template <typename T>
void apply_lut(const cv::Mat& stored, const std::vector<float>& lut, int clipped_code,
               LinearImage& out) {
  cv::parallel_for_(cv::Range(0, stored.rows), [&](const cv::Range& rows) {
    for (int row = rows.start; row < rows.end; ++row) {
      const T* src = stored.ptr<T>(row);
      float* dst = out.value.ptr<float>(row);
      uchar* sat = out.saturated.ptr<uchar>(row);
      for (int col = 0; col < stored.cols; ++col) {
        dst[col] = lut[src[col]];
        sat[col] = src[col] >= clipped_code ? 255 : 0;
      }
    }
  });
}

}  // namespace

// The curves are the import's (io/luminance.hpp), so an imported image and
// a captured one are undone alike.
double response_to_linear(double stored, const CameraResponse& response) {
  return to_linear(stored, response);
}

// The stored values are integers, so the response is evaluated once per code
// rather than once per pixel. The black level is a pedestal the sensor adds
// to the linear signal before the response is applied, so it is removed after
// the response is undone; values a little below it (read noise) stay negative
// so that averages over dark pixels are not biased.
std::vector<float> linearisation_lut(int depth, const SessionCamera& camera) {
  if (camera.black_level < 0.0 || camera.black_level >= 1.0) {
    throw std::invalid_argument("black level must be in [0, 1)");
  }
  const double scale = full_scale(depth);
  std::vector<float> lut(static_cast<size_t>(scale) + 1);
  for (size_t code = 0; code < lut.size(); ++code) {
    const double stored = static_cast<double>(code) / scale;
    lut[code] =
        static_cast<float>(response_to_linear(stored, camera.response) - camera.black_level);
  }
  return lut;
}

int saturation_code(int depth, const LinearisationParams& params) {
  return static_cast<int>(std::ceil(params.saturation_fraction * full_scale(depth)));
}

LinearImage linearise(const cv::Mat& stored, const SessionCamera& camera,
                      const LinearisationParams& params) {
  if (stored.channels() != 1)
    throw std::invalid_argument("image is not greyscale");
  const std::vector<float> lut = linearisation_lut(stored.depth(), camera);
  const int clipped = saturation_code(stored.depth(), params);
  LinearImage out{cv::Mat(stored.size(), CV_32FC1), cv::Mat(stored.size(), CV_8UC1)};
  if (stored.depth() == CV_8U) {
    apply_lut<uchar>(stored, lut, clipped, out);
  } else {
    apply_lut<ushort>(stored, lut, clipped, out);
  }
  return out;
}

}  // namespace horizon::pipeline
