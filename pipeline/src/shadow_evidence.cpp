#include "shadow_evidence.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <mutex>
#include <vector>

namespace horizon::pipeline::detail {
namespace {

constexpr std::uint8_t kGrown = 255;

// What one walk toward the lamp reads, per pixel: the first pass's inputs
// (its n . l, computed the same way) and the detected shadow.
struct GrowthInputs {
  const Work& work;
  const cv::Mat& seeds;
  float max_irradiance;  // in units of the albedo

  const cv::Mat& world_mm() const { return *work.world_mm; }
  float cosine_at(int row, int col) const { return work.cosine(row, col); }
  bool has_normal(int row, int col) const {
    return work.image->valid.ptr<std::uint8_t>(row)[col] != 0 &&
           work.maps->valid.ptr<std::uint8_t>(row)[col] != 0;
  }
  // No more light than a shadowed pixel gets (the albedo is positive
  // wherever there is a normal).
  bool looks_unlit(int row, int col) const {
    const float albedo = work.maps->albedo.ptr<float>(row)[col];
    return albedo > 0.0F && work.image->value.ptr<float>(row)[col] < max_irradiance * albedo;
  }
  bool is_seed(int row, int col) const { return seeds.ptr<std::uint8_t>(row)[col] != 0; }
};

// Pixel-space unit vector toward the lamp's foot point at a pixel, through
// the world positions of its neighbours (the homography's local Jacobian).
cv::Point2d lamp_step_px(const GrowthInputs& in, int row, int col) {
  const cv::Mat& world_mm = in.world_mm();
  const cv::Vec3d& lamp_mm = in.work.lamp_mm;
  const int c1 = col + 1 < world_mm.cols ? col + 1 : col - 1;
  const int r1 = row + 1 < world_mm.rows ? row + 1 : row - 1;
  const cv::Vec2f p = world_mm.ptr<cv::Vec2f>(row)[col];
  const cv::Vec2f along_col = (world_mm.ptr<cv::Vec2f>(row)[c1] - p) * static_cast<float>(c1 - col);
  const cv::Vec2f along_row = (world_mm.ptr<cv::Vec2f>(r1)[col] - p) * static_cast<float>(r1 - row);
  const cv::Matx22d jacobian(along_col[0], along_row[0], along_col[1], along_row[1]);
  const cv::Vec2d v = jacobian.inv() * cv::Vec2d(lamp_mm[0] - p[0], lamp_mm[1] - p[1]);
  const double n = std::max(std::hypot(v[0], v[1]), 1e-12);
  return {v[0] / n, v[1] / n};
}

// Walks from the shadow pixel (row, col) toward the lamp, collecting the
// pixels the shadow extends over: while n . l has not risen past its lowest
// value so far (the grazing point), the lamp grazes the pixel and it looks
// unlit. Stops at the image's edge, another shadow pixel or the first pixel
// that fails.
void walk_toward_lamp(const GrowthInputs& in, const GrazingShadowParams& params, int row, int col,
                      cv::Point2d step, std::vector<cv::Point>& grown) {
  float lowest = in.cosine_at(row, col);
  cv::Point last(col, row);
  for (int t = 1; t <= params.max_steps_px; ++t) {
    const cv::Point q(static_cast<int>(std::lround(col + t * step.x)),
                      static_cast<int>(std::lround(row + t * step.y)));
    if (q == last)
      continue;
    last = q;
    if (q.x < 0 || q.y < 0 || q.x >= in.seeds.cols || q.y >= in.seeds.rows)
      return;
    if (in.is_seed(q.y, q.x) || !in.has_normal(q.y, q.x))
      return;
    const float c = in.cosine_at(q.y, q.x);
    if (c >= params.max_cosine || c > lowest + params.cosine_tolerance || !in.looks_unlit(q.y, q.x))
      return;
    lowest = std::min(lowest, c);
    grown.push_back(q);
  }
}

// A shadow pixel with a neighbour out of shadow: only there can the pixel
// toward the lamp be out of shadow (checked first: it is cheaper than the
// lamp direction).
bool on_shadow_edge(const GrowthInputs& in, int row, int col) {
  for (int r = std::max(row - 1, 0); r <= std::min(row + 1, in.seeds.rows - 1); ++r) {
    for (int c = std::max(col - 1, 0); c <= std::min(col + 1, in.seeds.cols - 1); ++c) {
      if (!in.is_seed(r, c))
        return true;
    }
  }
  return false;
}

// A shadow pixel whose nearest pixel along `step` (toward the lamp) is not
// in shadow: where a walk starts.
bool faces_lit_side(const GrowthInputs& in, int row, int col, cv::Point2d step) {
  const int next_col = static_cast<int>(std::lround(col + step.x));
  const int next_row = static_cast<int>(std::lround(row + step.y));
  if (next_col < 0 || next_row < 0 || next_col >= in.seeds.cols || next_row >= in.seeds.rows)
    return false;
  return !in.is_seed(next_row, next_col);
}

}  // namespace

void grow_to_terminator(const Work& work, double ambient, const GrazingShadowParams& params,
                        const cv::Mat& shadow_seeds, cv::Mat& cast) {
  if (!params.grow_to_terminator || ambient <= 0.0)
    return;
  const GrowthInputs in{work, shadow_seeds,
                        static_cast<float>(params.max_ambient_multiple * ambient)};
  // Walks read only the seeds, so they are independent: each range collects
  // its pixels, painted once every walk is done (the same result in any order).
  std::vector<cv::Point> grown;
  std::mutex merging;
  cv::parallel_for_(cv::Range(0, cast.rows), [&](const cv::Range& rows) {
    std::vector<cv::Point> part;
    for (int row = rows.start; row < rows.end; ++row) {
      const std::uint8_t* seed = shadow_seeds.ptr<std::uint8_t>(row);
      for (int col = 0; col < cast.cols; ++col) {
        if (seed[col] == 0 || !in.has_normal(row, col) || !on_shadow_edge(in, row, col))
          continue;
        const cv::Point2d step = lamp_step_px(in, row, col);
        if (faces_lit_side(in, row, col, step))
          walk_toward_lamp(in, params, row, col, step, part);
      }
    }
    const std::lock_guard<std::mutex> lock(merging);
    grown.insert(grown.end(), part.begin(), part.end());
  });
  for (const cv::Point& p : grown)
    cast.ptr<std::uint8_t>(p.y)[p.x] = kGrown;
}

}  // namespace horizon::pipeline::detail
