// horizons_from_heights (integrate.hpp): exact horizons of a height field by
// sweeps along parallel pixel lines, one upper convex hull per line.

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "horizon/pipeline/integrate.hpp"
#include "plane_jacobian.hpp"

namespace horizon::pipeline {
namespace {

// The lines of one azimuth. Each steps one pixel along the grid's major axis
// toward the azimuth and `slope` pixels along the minor axis. A line samples
// the heights exactly on itself, interpolated between the two pixels across
// it, and writes its horizons to the nearest pixels, round(slope * i) across:
// the lines are shifted copies of each other and every pixel gets exactly one
// value, from a point at most half a pixel across the line from it. On the
// grid's axes and diagonals (slope 0 or +-1) the samples are the pixels.
struct SweepPlan {
  bool major_is_col = true;
  int major_len = 0, minor_len = 0;
  bool reversed = false;             // index i is major coordinate major_len - 1 - i
  bool ascending = true;             // the minor offsets never decrease along a line
  std::vector<int> offset;           // minor offset of the pixel written at index i
  std::vector<int> below;            // floor(slope * i): the pixel sampled at index i...
  std::vector<float> across;         // ...and the weight of the next one across
  double step_mm = 0;                // the world length of one step
  int first_line = 0, end_line = 0;  // minor coordinate of index 0, [first, end)
};

// One pixel step along a row (to the next column) or along a column.
cv::Vec2d unit_step(bool to_next_col, double sign) {
  return to_next_col ? cv::Vec2d(sign, 0.0) : cv::Vec2d(0.0, sign);
}

SweepPlan plan_sweep(double azimuth_deg, const cv::Matx22d& j, cv::Size size) {
  const double a = azimuth_deg * std::numbers::pi / 180.0;
  const cv::Vec2d dir(std::sin(a), std::cos(a));
  const cv::Vec2d px = j.inv() * dir;  // (col, row) per mm toward the azimuth
  SweepPlan plan;
  // Ties (the diagonals of a square grid) go to the rows, so a block of lines
  // reads neighbouring pixels of one row at each step.
  plan.major_is_col = std::abs(px[0]) > std::abs(px[1]) * (1.0 + 1e-9);
  const double major = plan.major_is_col ? px[0] : px[1];
  double slope = (plan.major_is_col ? px[1] : px[0]) / std::abs(major);
  if (std::abs(slope - std::round(slope)) < 1e-9)
    slope = std::round(slope);  // the axes and diagonals exactly, without rounding jitter
  plan.reversed = major < 0;
  plan.ascending = slope >= 0;
  plan.major_len = plan.major_is_col ? size.width : size.height;
  plan.minor_len = plan.major_is_col ? size.height : size.width;
  const auto n = static_cast<std::size_t>(plan.major_len);
  plan.offset.resize(n);
  plan.below.resize(n);
  plan.across.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double minor = slope * static_cast<double>(i);
    plan.offset[i] = static_cast<int>(std::lround(minor));
    plan.below[i] = static_cast<int>(std::floor(minor));
    plan.across[i] = static_cast<float>(minor - std::floor(minor));
  }
  const auto [lo, hi] = std::minmax_element(plan.offset.begin(), plan.offset.end());
  plan.first_line = -*hi;
  plan.end_line = plan.minor_len - *lo;
  const double sign = plan.reversed ? -1.0 : 1.0;
  plan.step_mm = cv::norm(
      j * (unit_step(plan.major_is_col, sign) + slope * unit_step(!plan.major_is_col, 1.0)));
  return plan;
}

struct Sample {
  double s;  // mm toward the azimuth
  double h;
};

// The steepest rise from a new sample (behind all others) to the upper convex
// hull of those ahead, the nearest last. Hull points under the segment from the
// new sample to the next one are inside the new hull, so they go for good.
double tangent(std::vector<Sample>& hull, const Sample& here) {
  while (hull.size() >= 2) {
    const Sample& nearer = hull[hull.size() - 1];
    const Sample& farther = hull[hull.size() - 2];
    if ((nearer.h - here.h) * (farther.s - here.s) > (farther.h - here.h) * (nearer.s - here.s))
      break;
    hull.pop_back();
  }
  if (hull.empty())
    return 0.0;
  return std::max(0.0, (hull.back().h - here.h) / (hull.back().s - here.s));
}

// A view of one image as (major, minor) coordinates.
struct Grid {
  std::ptrdiff_t major_stride, minor_stride;

  Grid(const cv::Mat& m, bool major_is_col)
      : major_stride(major_is_col ? 1 : static_cast<std::ptrdiff_t>(m.step1())),
        minor_stride(major_is_col ? static_cast<std::ptrdiff_t>(m.step1()) : 1) {}
  std::ptrdiff_t at(int major, int minor) const {
    return major * major_stride + minor * minor_stride;
  }
};

// The index range [lo, hi) of line `line` that lies on the grid.
std::pair<int, int> line_extent(const SweepPlan& plan, int line) {
  const auto& off = plan.offset;
  auto index = [&](auto pred) {
    return static_cast<int>(std::partition_point(off.begin(), off.end(), pred) - off.begin());
  };
  const int below = -line, above = plan.minor_len - line;  // offsets in [below, above) are on it
  if (plan.ascending)
    return {index([&](int o) { return o < below; }), index([&](int o) { return o < above; })};
  return {index([&](int o) { return o >= above; }), index([&](int o) { return o >= below; })};
}

// atan(t) in degrees for t >= 0, within 1e-5 degrees (Abramowitz and Stegun
// 4.4.49 on [0, 1], reflected beyond): libm's atanf took a third of the sweep.
float atan_deg(float t) {
  const bool beyond = t > 1.0f;
  const float x = beyond ? 1.0f / t : t;
  const float x2 = x * x;
  float p = 0.0028662257f;
  for (const float a : {-0.0161657367f, 0.0429096138f, -0.0752896400f, 0.1065626393f,
                        -0.1420889944f, 0.1999355085f, -0.3333314528f, 1.0f})
    p = p * x2 + a;
  const float rad = x * p;
  return (beyond ? std::numbers::pi_v<float> / 2 - rad : rad) *
         (180.0f / std::numbers::pi_v<float>);
}

// The height at `w` of the way from pixel `below` to the next across the line;
// at the grid's edge the pair moves inside and the height is extrapolated.
float across_line(const float* h, const Grid& in, int major, int below, float w, int minor_len) {
  const int q = std::clamp(below, 0, std::max(0, minor_len - 2));
  const float h0 = h[in.at(major, q)];
  const float h1 = minor_len < 2 ? h0 : h[in.at(major, q + 1)];
  return h0 + (static_cast<float>(below - q) + w) * (h1 - h0);
}

// Neighbouring lines are swept together, a step of each in turn, so each step
// reads a few cache lines however the lines run through memory.
constexpr int kLinesPerBlock = 32;

void sweep_block(const SweepPlan& plan, int first_line, const cv::Mat& height, cv::Mat& out,
                 std::vector<std::vector<Sample>>& hulls) {
  const Grid in(height, plan.major_is_col), to(out, plan.major_is_col);
  const float* h = height.ptr<float>();
  float* deg = out.ptr<float>();
  const int count = std::min(kLinesPerBlock, plan.end_line - first_line);
  std::array<std::pair<int, int>, kLinesPerBlock> extent;
  int top = 0, bottom = plan.major_len;
  for (int b = 0; b < count; ++b) {
    extent[static_cast<std::size_t>(b)] = line_extent(plan, first_line + b);
    top = std::max(top, extent[static_cast<std::size_t>(b)].second);
    bottom = std::min(bottom, extent[static_cast<std::size_t>(b)].first);
    hulls[static_cast<std::size_t>(b)].clear();
  }
  for (int i = top - 1; i >= bottom; --i) {
    const auto k = static_cast<std::size_t>(i);
    const int major = plan.reversed ? plan.major_len - 1 - i : i;
    const int minor = first_line + plan.offset[k];
    const int sampled = first_line + plan.below[k];
    const float w = plan.across[k];
    for (int b = 0; b < count; ++b) {
      const auto [lo, hi] = extent[static_cast<std::size_t>(b)];
      if (i < lo || i >= hi)
        continue;
      auto& hull = hulls[static_cast<std::size_t>(b)];
      const Sample here{static_cast<double>(i) * plan.step_mm,
                        w == 0.0f ? h[in.at(major, minor + b)]
                                  : across_line(h, in, major, sampled + b, w, plan.minor_len)};
      deg[to.at(major, minor + b)] = atan_deg(static_cast<float>(tangent(hull, here)));
      hull.push_back(here);
    }
  }
}

cv::Mat horizon_toward(const cv::Mat& height, const SweepPlan& plan) {
  cv::Mat out(height.size(), CV_32FC1);
  const int blocks = (plan.end_line - plan.first_line + kLinesPerBlock - 1) / kLinesPerBlock;
  cv::parallel_for_(cv::Range(0, blocks), [&](const cv::Range& range) {
    std::vector<std::vector<Sample>> hulls(kLinesPerBlock);
    for (int block = range.start; block < range.end; ++block)
      sweep_block(plan, plan.first_line + block * kLinesPerBlock, height, out, hulls);
  });
  return out;
}

}  // namespace

std::vector<cv::Mat> horizons_from_heights(const cv::Mat& height_mm, const cv::Matx33d& px_to_mm,
                                           const std::vector<double>& azimuths_deg) {
  if (height_mm.type() != CV_32FC1 || height_mm.empty())
    throw std::invalid_argument("horizons_from_heights needs a non-empty CV_32FC1 height map");
  const cv::Matx22d j = detail::centre_jacobian(px_to_mm, height_mm.size());
  std::vector<cv::Mat> horizons;
  for (const double azimuth : azimuths_deg)
    horizons.push_back(horizon_toward(height_mm, plan_sweep(azimuth, j, height_mm.size())));
  return horizons;
}

std::array<cv::Mat, 8> horizons_from_heights(const cv::Mat& height_mm,
                                             const cv::Matx33d& px_to_mm) {
  std::vector<double> azimuths;
  for (int k = 0; k < 8; ++k)
    azimuths.push_back(45.0 * k);
  std::vector<cv::Mat> found = horizons_from_heights(height_mm, px_to_mm, azimuths);
  std::array<cv::Mat, 8> horizons;
  for (std::size_t k = 0; k < horizons.size(); ++k)
    horizons[k] = found[k];
  return horizons;
}

}  // namespace horizon::pipeline
