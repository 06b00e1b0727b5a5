#include "horizon/pipeline/reference.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "horizon/pipeline/geometry.hpp"

namespace horizon::pipeline {
namespace {

void check_sizes(const LinearImage& target, const LinearImage& white, const cv::Mat& dark) {
  if (target.value.size() != white.value.size() ||
      (!dark.empty() && dark.size() != target.value.size())) {
    throw std::invalid_argument("target, white reference and dark frame differ in size");
  }
}

struct RowInputs {
  const float* target;
  const float* white;
  const float* dark;  // nullptr when there is no dark frame
  const uchar* target_clipped;
  const uchar* white_clipped;
};

}  // namespace

double reference_level(const cv::Mat& white_value, const cv::Mat& dark) {
  // A fresh Mat: assigning `white - dark` to a header sharing the reference's
  // buffer would overwrite the reference itself.
  cv::Mat reference;
  if (dark.empty()) {
    reference = white_value;
  } else {
    cv::subtract(white_value, dark, reference);
  }
  // A strided sample is enough for a trust threshold and keeps this cheap at 24 MP.
  std::vector<float> sample;
  const int step = std::max(1, static_cast<int>(std::sqrt(reference.total() / 65536.0)));
  for (int row = 0; row < reference.rows; row += step) {
    const float* src = reference.ptr<float>(row);
    for (int col = 0; col < reference.cols; col += step)
      sample.push_back(src[col]);
  }
  if (sample.empty())
    return 0.0;
  auto middle = sample.begin() + static_cast<std::ptrdiff_t>(sample.size() / 2);
  std::nth_element(sample.begin(), middle, sample.end());
  return *middle;
}

CorrectedImage correct_with_reference(const LinearImage& target, const LinearImage& white,
                                      const cv::Mat& dark, const cv::Vec3d& lamp_mm,
                                      const cv::Matx33d& px_to_mm, const ReferenceParams& params) {
  check_sizes(target, white, dark);
  const double level = reference_level(white.value, dark);
  if (level <= 0.0) {
    throw std::invalid_argument(
        "the white reference is black: the lamp did not light it (dead bulb, relay or wiring?)");
  }
  const auto min_reference = static_cast<float>(params.min_reference_fraction * level);
  const cv::Size size = target.value.size();
  CorrectedImage out{cv::Mat(size, CV_32FC1), cv::Mat(size, CV_8UC1)};
  cv::parallel_for_(cv::Range(0, size.height), [&](const cv::Range& rows) {
    for (int row = rows.start; row < rows.end; ++row) {
      const RowInputs in{target.value.ptr<float>(row), white.value.ptr<float>(row),
                         dark.empty() ? nullptr : dark.ptr<float>(row),
                         target.saturated.ptr<uchar>(row), white.saturated.ptr<uchar>(row)};
      float* value = out.value.ptr<float>(row);
      uchar* valid = out.valid.ptr<uchar>(row);
      for (int col = 0; col < size.width; ++col) {
        const float d = in.dark ? in.dark[col] : 0.0f;
        const float reference = in.white[col] - d;
        const float observed = std::max(in.target[col] - d, 0.0f);
        const cv::Point2d p = pixel_to_world(px_to_mm, col, row);
        const LampRay ray = lamp_ray(lamp_mm, static_cast<float>(p.x), static_cast<float>(p.y));
        const bool trusted =
            reference >= min_reference && !in.target_clipped[col] && !in.white_clipped[col];
        value[col] = trusted ? observed * ray.direction[2] / reference : 0.0f;
        valid[col] = trusted ? 255 : 0;
      }
    }
  });
  return out;
}

}  // namespace horizon::pipeline
