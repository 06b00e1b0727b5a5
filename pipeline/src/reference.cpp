#include "horizon/pipeline/reference.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "horizon/pipeline/geometry.hpp"

namespace horizon::pipeline {
namespace {

void check_inputs(const LampImages& images, const cv::Mat& dark) {
  const cv::Mat& t = images.target;
  const cv::Mat& w = images.white;
  if (t.size() != w.size() || (!dark.empty() && dark.size() != t.size())) {
    throw std::invalid_argument("target, white reference and dark frame differ in size");
  }
  if (t.type() != w.type() || (t.type() != CV_8UC1 && t.type() != CV_16UC1)) {
    throw std::invalid_argument("target and white reference must both be 8- or 16-bit grey");
  }
  if (!dark.empty() && dark.type() != CV_32FC1) {
    throw std::invalid_argument("the dark frame must be linearised first");
  }
}

template <typename T>
float linear_at(const cv::Mat& stored, const std::vector<float>& lut, int row, int col) {
  return lut[stored.ptr<T>(row)[col]];
}

// Median of the dark-subtracted reference, the level the trust limit is
// relative to. A strided sample is enough for a threshold and stays cheap at 24 MP.
template <typename T>
float reference_level(const cv::Mat& white, const cv::Mat& dark, const std::vector<float>& lut) {
  std::vector<float> sample;
  const int step = std::max(1, static_cast<int>(std::sqrt(white.total() / 65536.0)));
  for (int row = 0; row < white.rows; row += step) {
    for (int col = 0; col < white.cols; col += step) {
      const float d = dark.empty() ? 0.0f : dark.at<float>(row, col);
      sample.push_back(linear_at<T>(white, lut, row, col) - d);
    }
  }
  auto middle = sample.begin() + static_cast<std::ptrdiff_t>(sample.size() / 2);
  std::nth_element(sample.begin(), middle, sample.end());
  return *middle;
}

struct Correction {
  const std::vector<float>& lut;
  int clipped_code;
  float min_reference;
  cv::Vec3d lamp_mm;
  cv::Matx33d px_to_mm;
};

template <typename T>
void correct_rows(const LampImages& in, const cv::Mat& dark, const Correction& c,
                  CorrectedImage& out) {
  cv::parallel_for_(cv::Range(0, in.target.rows), [&](const cv::Range& rows) {
    for (int row = rows.start; row < rows.end; ++row) {
      const T* target = in.target.ptr<T>(row);
      const T* white = in.white.ptr<T>(row);
      const float* dark_row = dark.empty() ? nullptr : dark.ptr<float>(row);
      float* value = out.value.ptr<float>(row);
      uchar* valid = out.valid.ptr<uchar>(row);
      for (int col = 0; col < in.target.cols; ++col) {
        const float d = dark_row ? dark_row[col] : 0.0f;
        const float reference = c.lut[white[col]] - d;
        const bool trusted = reference >= c.min_reference && target[col] < c.clipped_code &&
                             white[col] < c.clipped_code;
        if (!trusted) {
          value[col] = 0.0f;
          valid[col] = 0;
          continue;
        }
        const cv::Point2d p = pixel_to_world(c.px_to_mm, col, row);
        const LampRay ray = lamp_ray(c.lamp_mm, static_cast<float>(p.x), static_cast<float>(p.y));
        value[col] = std::max(c.lut[target[col]] - d, 0.0f) * ray.direction[2] / reference;
        valid[col] = 255;
      }
    }
  });
}

template <typename T>
CorrectedImage correct(const LampImages& images, const cv::Mat& dark, const SessionCamera& camera,
                       const cv::Vec3d& lamp_mm, const cv::Matx33d& px_to_mm,
                       const ReferenceParams& params, const LinearisationParams& linearisation) {
  const std::vector<float> lut = linearisation_lut(images.target.depth(), camera);
  const float level = reference_level<T>(images.white, dark, lut);
  if (level <= 0.0f) {
    throw std::invalid_argument(
        "the white reference is black: the lamp did not light it (dead bulb, relay or wiring?)");
  }
  const Correction c{lut, saturation_code(images.target.depth(), linearisation),
                     static_cast<float>(params.min_reference_fraction) * level, lamp_mm, px_to_mm};
  CorrectedImage out{cv::Mat(images.target.size(), CV_32FC1),
                     cv::Mat(images.target.size(), CV_8UC1)};
  correct_rows<T>(images, dark, c, out);
  return out;
}

}  // namespace

CorrectedImage correct_with_reference(const LampImages& images, const cv::Mat& dark_linear,
                                      const SessionCamera& camera, const cv::Vec3d& lamp_mm,
                                      const cv::Matx33d& px_to_mm, const ReferenceParams& params,
                                      const LinearisationParams& linearisation) {
  check_inputs(images, dark_linear);
  if (images.target.depth() == CV_8U) {
    return correct<uchar>(images, dark_linear, camera, lamp_mm, px_to_mm, params, linearisation);
  }
  return correct<ushort>(images, dark_linear, camera, lamp_mm, px_to_mm, params, linearisation);
}

}  // namespace horizon::pipeline
