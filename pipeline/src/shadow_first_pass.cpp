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

// One lamp's row of the first pass; `cosines` is scratch for the row.
void compare_row(const FirstPassLamp& lamp, const NormalMaps& maps, const cv::Mat& world_mm,
                 const ShadowParams& params, int row, std::vector<float>& cosines,
                 FirstPassSums& part) {
  const int width = world_mm.cols;
  const auto range = static_cast<float>(params.ratio_range);
  row_cosines(lamp.lamp_mm, world_mm.ptr<cv::Vec2f>(row), maps.normals.ptr<cv::Vec3f>(row), width,
              cosines.data());
  const float* value = lamp.image->value.ptr<float>(row);
  const std::uint8_t* image_ok = lamp.image->valid.ptr<std::uint8_t>(row);
  const float* albedo = maps.albedo.ptr<float>(row);
  const std::uint8_t* normal_ok = maps.valid.ptr<std::uint8_t>(row);
  float* ratio = lamp.out->ratio.ptr<float>(row);
  std::uint8_t* attached = lamp.out->attached.ptr<std::uint8_t>(row);
  std::uint8_t* valid = lamp.out->valid.ptr<std::uint8_t>(row);
  for (int col = 0; col < width; ++col) {
    ratio[col] = 0.0F;
    attached[col] = 0;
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
    valid[col] = kOn;
    ++part.known;
    part.add(ratio[col]);
  }
}

// Every lamp's counts, one worker's share.
struct AllLampSums {
  std::vector<FirstPassSums> lamps;
  AllLampSums empty_like() const {
    AllLampSums out;
    for (const FirstPassSums& lamp : lamps)
      out.lamps.push_back(lamp.empty_like());
    return out;
  }
  void merge(const AllLampSums& other) {
    for (size_t k = 0; k < lamps.size(); ++k)
      lamps[k].merge(other.lamps[k]);
  }
};

}  // namespace

void predict_and_compare(const std::vector<FirstPassLamp>& lamps, const NormalMaps& maps,
                         const cv::Mat& world_mm, const ShadowParams& params) {
  AllLampSums total;
  for (const FirstPassLamp& lamp : lamps)
    total.lamps.push_back(lamp.sums->empty_like());
  parallel_rows(world_mm.rows, total, [&](const cv::Range& rows, AllLampSums& part) {
    // A few rows at a time, lamp after lamp: the rows' shared inputs stay in
    // the L2 cache for every lamp, while each lamp's histograms stay in L1
    // for several rows.
    constexpr int kRowsPerBlock = 4;
    std::vector<float> cosines(static_cast<size_t>(world_mm.cols));
    for (int block = rows.start; block < rows.end; block += kRowsPerBlock) {
      const int block_end = std::min(rows.end, block + kRowsPerBlock);
      for (size_t k = 0; k < lamps.size(); ++k) {
        for (int row = block; row < block_end; ++row)
          compare_row(lamps[k], maps, world_mm, params, row, cosines, part.lamps[k]);
      }
    }
  });
  for (size_t k = 0; k < lamps.size(); ++k)
    lamps[k].sums->merge(total.lamps[k]);
}

}  // namespace horizon::pipeline::detail
