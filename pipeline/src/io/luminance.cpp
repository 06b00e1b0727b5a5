#include "horizon/pipeline/io/luminance.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <vector>

namespace horizon::pipeline {
namespace {

template <typename T>
std::vector<float> linear_lut(const CameraResponse& response) {
  const int top = std::numeric_limits<T>::max();
  std::vector<float> lut(static_cast<std::size_t>(top) + 1);
  for (int code = 0; code <= top; ++code)
    lut[static_cast<std::size_t>(code)] =
        static_cast<float>(to_linear(static_cast<double>(code) / top, response));
  return lut;
}

// Linear luminance per pixel, or -1 where a channel is clipped.
template <typename T>
cv::Mat linear_luminance(const cv::Mat& image, const CameraResponse& response) {
  const auto lut = linear_lut<T>(response);
  const T top = std::numeric_limits<T>::max();
  const int channels = image.channels();
  cv::Mat y(image.size(), CV_32F);
  cv::parallel_for_(cv::Range(0, image.rows), [&](const cv::Range& rows) {
    for (int row = rows.start; row < rows.end; ++row) {
      const T* src = image.ptr<T>(row);
      float* dst = y.ptr<float>(row);
      for (int col = 0; col < image.cols; ++col, src += channels) {
        const bool clipped = src[0] == top || src[1] == top || src[2] == top;
        // OpenCV keeps colour as B, G, R.
        dst[col] = clipped ? -1.0f
                           : static_cast<float>(kLumaB * lut[src[0]] + kLumaG * lut[src[1]] +
                                                kLumaR * lut[src[2]]);
      }
    }
  });
  return y;
}

cv::Mat encode_16(const cv::Mat& y, const CameraResponse& response) {
  cv::Mat out(y.size(), CV_16U);
  cv::parallel_for_(cv::Range(0, y.rows), [&](const cv::Range& rows) {
    for (int row = rows.start; row < rows.end; ++row) {
      const float* src = y.ptr<float>(row);
      auto* dst = out.ptr<std::uint16_t>(row);
      for (int col = 0; col < y.cols; ++col) {
        const double stored = src[col] < 0 ? 1.0 : from_linear(src[col], response);
        dst[col] = static_cast<std::uint16_t>(std::lround(std::clamp(stored, 0.0, 1.0) * 65535.0));
      }
    }
  });
  return out;
}

}  // namespace

CameraResponse default_response(int depth) {
  return depth == CV_8U ? CameraResponse{Response::Srgb, 1.0}
                        : CameraResponse{Response::Linear, 1.0};
}

double to_linear(double stored, const CameraResponse& response) {
  switch (response.kind) {
    case Response::Linear:
      return stored;
    case Response::Srgb:
      return stored <= 0.04045 ? stored / 12.92 : std::pow((stored + 0.055) / 1.055, 2.4);
    case Response::Gamma:
      return std::pow(stored, response.gamma);
  }
  return stored;
}

double from_linear(double linear, const CameraResponse& response) {
  linear = std::max(linear, 0.0);
  switch (response.kind) {
    case Response::Linear:
      return linear;
    case Response::Srgb:
      return linear <= 0.0031308 ? linear * 12.92 : 1.055 * std::pow(linear, 1.0 / 2.4) - 0.055;
    case Response::Gamma:
      return std::pow(linear, 1.0 / response.gamma);
  }
  return linear;
}

cv::Mat session_luminance(const cv::Mat& image, const CameraResponse& response) {
  const int depth = image.depth();
  if (image.empty() || (depth != CV_8U && depth != CV_16U))
    throw std::invalid_argument("expected an 8- or 16-bit image");
  if (image.channels() == 1) {
    cv::Mat wide;
    image.convertTo(wide, CV_16U, depth == CV_8U ? 257.0 : 1.0);
    return wide;
  }
  if (image.channels() != 3 && image.channels() != 4)
    throw std::invalid_argument("expected 1, 3 or 4 channels, got " +
                                std::to_string(image.channels()));
  const cv::Mat y = depth == CV_8U ? linear_luminance<std::uint8_t>(image, response)
                                   : linear_luminance<std::uint16_t>(image, response);
  return encode_16(y, response);
}

}  // namespace horizon::pipeline
