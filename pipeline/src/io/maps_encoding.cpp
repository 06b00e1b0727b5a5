#include "maps_encoding.hpp"

#include <opencv2/imgproc.hpp>

namespace horizon::pipeline::io_detail {
namespace {

constexpr double kFullScale = 65535.0;

// Scales [low, high] onto [0, 65535], clamping first; convertTo rounds to nearest.
cv::Mat quantise(const cv::Mat& values, double low, double high) {
  cv::Mat clamped;
  cv::max(values, cv::Scalar::all(low), clamped);
  cv::min(clamped, cv::Scalar::all(high), clamped);
  cv::Mat stored;
  clamped.convertTo(stored, CV_MAKETYPE(CV_16U, values.channels()), kFullScale / (high - low),
                    -low * kFullScale / (high - low));
  return stored;
}

cv::Mat dequantise(const cv::Mat& stored, double low, double high) {
  cv::Mat values;
  stored.convertTo(values, CV_MAKETYPE(CV_32F, stored.channels()), (high - low) / kFullScale, low);
  return values;
}

}  // namespace

cv::Mat encode_elevation(const cv::Mat& elevation_deg) {
  return quantise(elevation_deg, 0, 90);
}
cv::Mat decode_elevation(const cv::Mat& stored) {
  return dequantise(stored, 0, 90);
}

cv::Mat encode_normals(const cv::Mat& normals) {
  cv::Mat bgr;
  cv::cvtColor(quantise(normals, -1, 1), bgr, cv::COLOR_RGB2BGR);
  return bgr;
}

cv::Mat decode_normals(const cv::Mat& stored_bgr) {
  cv::Mat rgb;
  cv::cvtColor(stored_bgr, rgb, cv::COLOR_BGR2RGB);
  return dequantise(rgb, -1, 1);
}

cv::Mat encode_albedo(const cv::Mat& albedo, double scale) {
  return quantise(albedo, 0, scale);
}
cv::Mat decode_albedo(const cv::Mat& stored, double scale) {
  return dequantise(stored, 0, scale);
}

}  // namespace horizon::pipeline::io_detail
