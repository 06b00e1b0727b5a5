#include "horizon/pipeline/reference.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "lamp_rows.hpp"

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

// Pixels per run along a row: the run's scratch rows stay in L1.
constexpr int kCorrectionRun = 256;

// One run of pixels. The lookup tables are gathers, so they get a loop of
// their own; the rest (dark frame, trust, eq. 1) is branch-free and
// vectorises, the lamp cosine included. Conditions combine with &, not &&:
// a short-circuit is a branch, which stops the vectoriser.
template <typename T>
void correct_run(const T* target, const T* white, const float* dark, const float* cosine, int count,
                 const Correction& c, float* value, uchar* valid) {
  float target_linear[kCorrectionRun];
  float white_linear[kCorrectionRun];
  for (int i = 0; i < count; ++i) {
    target_linear[i] = c.lut[target[i]];
    white_linear[i] = c.lut[white[i]];
  }
  const int clipped = c.clipped_code;
  const float min_reference = c.min_reference;
  for (int i = 0; i < count; ++i) {
    const float reference = white_linear[i] - dark[i];
    const bool trusted = (reference >= min_reference) & (static_cast<int>(target[i]) < clipped) &
                         (static_cast<int>(white[i]) < clipped);
    const float corrected = std::max(target_linear[i] - dark[i], 0.0f) * cosine[i] / reference;
    // An untrusted pixel's bits are masked to +0. (A select, even one
    // spelt as `trusted ? ~0u : 0u`, lets GCC move the division into a
    // branch, which stops the vectoriser.)
    const std::uint32_t keep = 0u - static_cast<std::uint32_t>(trusted);
    value[i] = std::bit_cast<float>(std::bit_cast<std::uint32_t>(corrected) & keep);
    valid[i] = trusted ? 255 : 0;
  }
}

template <typename T>
void correct_rows(const LampImages& in, const cv::Mat& dark, const Correction& c,
                  CorrectedImage& out) {
  cv::parallel_for_(cv::Range(0, in.target.rows), [&](const cv::Range& rows) {
    float x_mm[kCorrectionRun], y_mm[kCorrectionRun], cosine[kCorrectionRun];
    // Without a dark frame, zero is subtracted (exact, the same floats).
    const float no_dark[kCorrectionRun] = {};
    for (int row = rows.start; row < rows.end; ++row) {
      const float* dark_row = dark.empty() ? nullptr : dark.ptr<float>(row);
      for (int col = 0; col < in.target.cols; col += kCorrectionRun) {
        const int count = std::min(kCorrectionRun, in.target.cols - col);
        detail::row_world_positions(c.px_to_mm, row, col, count, x_mm, y_mm);
        detail::row_lamp_cosines(c.lamp_mm, x_mm, y_mm, count, cosine);
        correct_run<T>(in.target.ptr<T>(row) + col, in.white.ptr<T>(row) + col,
                       dark_row ? dark_row + col : no_dark, cosine, count, c,
                       out.value.ptr<float>(row) + col, out.valid.ptr<uchar>(row) + col);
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
