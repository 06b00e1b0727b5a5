#include "shadow_first_pass.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace horizon::pipeline::detail {
namespace {

constexpr std::uint8_t kOn = 255;

// n . l for a row of pixels, every pixel, valid or not: the same operations
// as Work::cosine (lamp_ray, then Vec3f::dot from 0), in a loop without
// branches that the compiler vectorises (this file is built with -O3
// -fno-math-errno, which changes no result, only lets sqrt vectorise).
void row_cosines(const cv::Vec3d& lamp_mm, const cv::Vec2f* world, const cv::Vec3f* normal,
                 int width, float* cosine) {
  const auto lx = static_cast<float>(lamp_mm[0]);
  const auto ly = static_cast<float>(lamp_mm[1]);
  const auto dz = static_cast<float>(lamp_mm[2]);
  const float* w = world[0].val;
  const float* n = normal[0].val;
  for (int col = 0; col < width; ++col) {
    const float dx = lx - w[2 * col];
    const float dy = ly - w[2 * col + 1];
    const float d = std::sqrt(dx * dx + dy * dy + dz * dz);
    float dot = 0.0F;
    dot += n[3 * col] * (dx / d);
    dot += n[3 * col + 1] * (dy / d);
    dot += n[3 * col + 2] * (dz / d);
    cosine[col] = dot;
  }
}

}  // namespace

// Fills ratio, attached, valid and the mask of pixels whose ratio is
// meaningful in one pass, every pixel written (no zeroing pass first), and
// counts the ratios' histogram for their median.
void predict_and_compare(const CorrectedImage& image, const NormalMaps& maps,
                         const cv::Vec3d& lamp_mm, const cv::Mat& world_mm,
                         const ShadowParams& params, LampShadows& out, Work& work,
                         FirstPassSums& sums) {
  const cv::Size size = image.value.size();
  const auto range = static_cast<float>(params.ratio_range);
  parallel_rows(size.height, sums, [&](const cv::Range& rows, FirstPassSums& part) {
    std::vector<float> cosines(static_cast<size_t>(size.width));
    for (int row = rows.start; row < rows.end; ++row) {
      row_cosines(lamp_mm, world_mm.ptr<cv::Vec2f>(row), maps.normals.ptr<cv::Vec3f>(row),
                  size.width, cosines.data());
      const float* value = image.value.ptr<float>(row);
      const std::uint8_t* image_ok = image.valid.ptr<std::uint8_t>(row);
      const float* albedo = maps.albedo.ptr<float>(row);
      const std::uint8_t* normal_ok = maps.valid.ptr<std::uint8_t>(row);
      float* ratio = out.ratio.ptr<float>(row);
      std::uint8_t* attached = out.attached.ptr<std::uint8_t>(row);
      std::uint8_t* valid = out.valid.ptr<std::uint8_t>(row);
      std::uint8_t* known = work.has_ratio.ptr<std::uint8_t>(row);
      for (int col = 0; col < size.width; ++col) {
        ratio[col] = 0.0F;
        attached[col] = 0;
        known[col] = 0;
        // Pixels without a normal are classified by grey level (bitwise, as
        // the masks were combined before).
        const auto no_normal = static_cast<std::uint8_t>(image_ok[col] & ~normal_ok[col]);
        valid[col] = no_normal;
        part.no_normal += no_normal ? 1 : 0;
        if (!image_ok[col] || !normal_ok[col])
          continue;
        const float cosine = cosines[static_cast<size_t>(col)];
        if (cosine <= params.attached_max_cosine) {
          attached[col] = kOn;
          valid[col] = kOn;
          continue;
        }
        const float predicted = albedo[col] * cosine;
        ratio[col] = std::min(value[col] / predicted, range);
        known[col] = kOn;
        valid[col] = kOn;
        ++part.known;
        part.add(ratio[col]);
      }
    }
  });
}

}  // namespace horizon::pipeline::detail
