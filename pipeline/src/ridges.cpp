#include "horizon/pipeline/ridges.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <utility>
#include <vector>

#include "horizon/pipeline/geometry.hpp"
#include "mask_value.hpp"
#include "plane_jacobian.hpp"
#include "ridge_state_map.hpp"
#include "rounding.hpp"
#include "zeroed_mat.hpp"

namespace horizon::pipeline {
namespace {

using detail::kOn;
constexpr double kMarchStep = 0.5;  // pixels; finer than a pixel so corners are not skipped

using State = detail::RidgeState;
using StateMap = detail::RidgeStateMap;

// The march from a shadow pixel along `step` (a unit pixel vector): the
// distance in pixels to the first lit sample (the shadow's edge lies within
// the half step before it), or a negative value when the
// shadow runs into unknown pixels, off the image or beyond `limit`.
double shadow_run(const StateMap& map, cv::Point2d from, cv::Point2d step, double limit) {
  // Samples between pixel centres and edges never fall on a rounding tie.
  for (double t = 0.5 * kMarchStep; t <= limit; t += kMarchStep) {
    const State s = map.at(from.x + t * step.x, from.y + t * step.y);
    if (s == State::lit)
      return t;
    if (s == State::unknown)
      return -1.0;
  }
  return -1.0;
}

cv::Point2d rotate(cv::Point2d v, double radians) {
  const double c = std::cos(radians), s = std::sin(radians);
  return {c * v.x - s * v.y, s * v.x + c * v.y};
}

struct Candidate {
  bool boundary = false;  // a shadow pixel whose neighbour toward the lamp is lit
  bool accepted = false;
  float height_mm = 0.0F;
  cv::Vec2f point_mm;
  cv::Vec2f end_px;
};

// The two-steps, far-end and aperture tests and the height for one pixel.
Candidate test_pixel(const StateMap& map, const cv::Matx33d& px_to_mm, const cv::Vec3d& lamp_mm,
                     const RidgeParams& params, int col, int row) {
  Candidate c;
  if (!map.region(col, row))
    return c;
  const cv::Point2d u = detail::toward_lamp_px(px_to_mm, lamp_mm, col, row);
  const cv::Point2d p(col, row);
  if (map.at(p.x + u.x, p.y + u.y) != State::lit)
    return c;
  c.boundary = true;
  if (map.at(p.x + 2 * u.x, p.y + 2 * u.y) != State::lit)
    return c;
  const cv::Point2d away = -u;
  const double length = shadow_run(map, p, away, params.max_shadow_length_px);
  if (length <= 0.0)
    return c;
  const double needed = std::min(params.aperture_cutoff_px, length) - kMarchStep;
  const double beta = params.aperture_beta_deg * CV_PI / 180.0;
  for (const double side : {beta, -beta}) {
    const double run = shadow_run(map, p, rotate(away, side), needed + kMarchStep);
    if (run >= 0.0 && run < needed)
      return c;
  }
  // The shadow's edges lie half a step before the lit samples on either side.
  const cv::Point2d edge_px = p + u * (0.5 * 1.0);
  const cv::Point2d end_px = p + away * (length - 0.5 * kMarchStep);
  const cv::Point2d edge = pixel_to_world(px_to_mm, edge_px.x, edge_px.y);
  const cv::Point2d end = pixel_to_world(px_to_mm, end_px.x, end_px.y);
  // Collinear: the far end, the occluding point and the lamp.
  const double run_mm = std::hypot(edge.x - end.x, edge.y - end.y);
  const double lamp_run_mm = std::hypot(lamp_mm[0] - end.x, lamp_mm[1] - end.y);
  c.height_mm = static_cast<float>(run_mm * lamp_mm[2] / std::max(lamp_run_mm, 1e-9));
  c.point_mm = cv::Vec2f(static_cast<float>(edge.x), static_cast<float>(edge.y));
  c.end_px = cv::Vec2f(static_cast<float>(end_px.x), static_cast<float>(end_px.y));
  c.accepted = true;
  return c;
}

// Rejected boundary pixels between ridge pixels on both sides within the gap
// are linked into the ridge, with the mean height and point of the closest
// such pair (the ridge the gap interrupts, not a nearby one). Links are found
// on the unlinked ridge first, then applied.
void link_gaps(const std::vector<cv::Point>& rejected, LampRidges& out, int gap,
               std::vector<cv::Point>& ridge_pixels) {
  const cv::Mat& ridge = out.ridge;
  struct Link {
    cv::Point at;
    float height;
    cv::Vec2f point;
    cv::Vec2f end;
  };
  std::vector<Link> links;
  std::vector<cv::Point> near;
  for (const cv::Point& here : rejected) {
    const int row = here.y, col = here.x;
    near.clear();
    for (int dr = -gap; dr <= gap; ++dr) {
      for (int dc = -gap; dc <= gap; ++dc) {
        const int r = row + dr, c = col + dc;
        if (r >= 0 && c >= 0 && r < ridge.rows && c < ridge.cols && ridge.at<std::uint8_t>(r, c))
          near.emplace_back(dc, dr);
      }
    }
    int best_i = -1, best_j = -1;
    double best = 0.0;
    for (size_t i = 0; i < near.size(); ++i) {
      for (size_t j = i + 1; j < near.size(); ++j) {
        if (near[i].dot(near[j]) >= 0)
          continue;  // not on opposite sides
        const double spread = cv::norm(near[i]) + cv::norm(near[j]);
        if (best_i < 0 || spread < best) {
          best = spread;
          best_i = static_cast<int>(i);
          best_j = static_cast<int>(j);
        }
      }
    }
    if (best_i < 0)
      continue;
    const cv::Point a = cv::Point(col, row) + near[static_cast<size_t>(best_i)];
    const cv::Point b = cv::Point(col, row) + near[static_cast<size_t>(best_j)];
    links.push_back({here, 0.5F * (out.height_mm.at<float>(a) + out.height_mm.at<float>(b)),
                     0.5F * (out.point_mm.at<cv::Vec2f>(a) + out.point_mm.at<cv::Vec2f>(b)),
                     0.5F * (out.end_px.at<cv::Vec2f>(a) + out.end_px.at<cv::Vec2f>(b))});
  }
  for (const Link& link : links) {
    out.height_mm.at<float>(link.at) = link.height;
    out.point_mm.at<cv::Vec2f>(link.at) = link.point;
    out.end_px.at<cv::Vec2f>(link.at) = link.end;
    out.ridge.at<std::uint8_t>(link.at) = kOn;
    ridge_pixels.push_back(link.at);
    ++out.accepted;
  }
}

// Ridge pixels in row-major order with each row's range, so neighbours are
// found by binary search (ridges are sparse: no full-image label map).
class SparseRidge {
 public:
  SparseRidge(std::vector<cv::Point> pixels, int rows) : pixels_(std::move(pixels)) {
    std::sort(pixels_.begin(), pixels_.end(), [](const cv::Point& a, const cv::Point& b) {
      return a.y != b.y ? a.y < b.y : a.x < b.x;
    });
    row_begin_.assign(static_cast<size_t>(rows) + 1, 0);
    for (const cv::Point& p : pixels_)
      ++row_begin_[static_cast<size_t>(p.y) + 1];
    for (size_t r = 1; r < row_begin_.size(); ++r)
      row_begin_[r] += row_begin_[r - 1];
  }
  const std::vector<cv::Point>& pixels() const { return pixels_; }
  int rows() const { return static_cast<int>(row_begin_.size()) - 1; }
  // Indices [first, last) of the pixels of `row` with columns in [from, to].
  std::pair<size_t, size_t> span(int row, int from, int to) const {
    const auto begin = pixels_.begin() + static_cast<std::ptrdiff_t>(row_begin_[row]);
    const auto end = pixels_.begin() + static_cast<std::ptrdiff_t>(row_begin_[row + 1]);
    const auto first =
        std::lower_bound(begin, end, from, [](const cv::Point& p, int c) { return p.x < c; });
    const auto last =
        std::upper_bound(first, end, to, [](int c, const cv::Point& p) { return c < p.x; });
    return {static_cast<size_t>(first - pixels_.begin()),
            static_cast<size_t>(last - pixels_.begin())};
  }

 private:
  std::vector<cv::Point> pixels_;
  std::vector<size_t> row_begin_;
};

// 8-connected ridge labels by union-find over the sparse pixels.
std::vector<size_t> ridge_labels(const SparseRidge& ridge) {
  const std::vector<cv::Point>& px = ridge.pixels();
  std::vector<size_t> parent(px.size());
  for (size_t i = 0; i < px.size(); ++i)
    parent[i] = i;
  const auto find = [&](size_t i) {
    while (parent[i] != i)
      i = parent[i] = parent[parent[i]];
    return i;
  };
  for (size_t i = 0; i < px.size(); ++i) {
    if (px[i].y == 0)
      continue;
    const auto [first, last] = ridge.span(px[i].y - 1, px[i].x - 1, px[i].x + 1);
    for (size_t j = first; j < last; ++j)
      parent[find(j)] = find(i);
    if (i > 0 && px[i - 1].y == px[i].y && px[i - 1].x == px[i].x - 1)
      parent[find(i - 1)] = find(i);
  }
  for (size_t i = 0; i < px.size(); ++i)
    parent[i] = find(i);
  return parent;
}

// Low-pass filter of the heights along each ridge: the mean over the pixels of
// the same connected ridge within the radius.
void smooth_heights(LampRidges& out, const SparseRidge& ridge, double radius) {
  const std::vector<cv::Point>& px = ridge.pixels();
  const std::vector<size_t> label = ridge_labels(ridge);
  std::vector<float> heights(px.size());
  for (size_t i = 0; i < px.size(); ++i)
    heights[i] = out.height_mm.at<float>(px[i]);
  const int reach = static_cast<int>(std::floor(radius));
  for (size_t i = 0; i < px.size(); ++i) {
    const int row = px[i].y, col = px[i].x;
    double sum = 0.0;
    int n = 0;
    for (int dr = -reach; dr <= reach; ++dr) {
      const int r = row + dr;
      if (r < 0 || r >= ridge.rows())
        continue;
      const auto [first, last] = ridge.span(r, col - reach, col + reach);
      for (size_t j = first; j < last; ++j) {
        const int dc = px[j].x - col;
        if (dr * dr + dc * dc > radius * radius || label[j] != label[i])
          continue;
        sum += heights[j];
        ++n;
      }
    }
    out.height_mm.at<float>(px[i]) = static_cast<float>(sum / n);
  }
}

// What the test found in one row.
struct RowFinds {
  int candidates = 0;
  std::vector<cv::Point> accepted;
  std::vector<cv::Point> rejected;  // boundary pixels that failed a test
};

}  // namespace

LampRidges find_ridges(const LampShadows& shadows, const cv::Vec3d& lamp_mm,
                       const cv::Matx33d& px_to_mm, const RidgeParams& params) {
  const StateMap map(shadows);
  const cv::Size size = map.size();
  LampRidges out;
  // Heights and points are written at the ridge pixels only.
  out.ridge = detail::zeroed_mat(size, CV_8UC1);
  out.height_mm = detail::zeroed_mat(size, CV_32FC1);
  out.point_mm = detail::zeroed_mat(size, CV_32FC2);
  out.end_px = detail::zeroed_mat(size, CV_32FC2);
  std::vector<RowFinds> finds(static_cast<size_t>(size.height));
  cv::parallel_for_(cv::Range(0, size.height), [&](const cv::Range& rows) {
    for (int row = rows.start; row < rows.end; ++row) {
      const std::uint8_t* state = map.row_states(row);
      RowFinds& found = finds[static_cast<size_t>(row)];
      for (int col = 0; col < size.width; ++col) {
        // Only pixels of cast regions can be ridge candidates, and only those
        // with a lit neighbour: the step toward the lamp is a unit vector, so
        // it rounds to one of the 8 neighbours (never the pixel itself).
        if (state[col] != static_cast<std::uint8_t>(State::shadow) || !map.lit_neighbour(col, row))
          continue;
        const Candidate c = test_pixel(map, px_to_mm, lamp_mm, params, col, row);
        if (!c.boundary)
          continue;
        ++found.candidates;
        if (!c.accepted) {
          found.rejected.emplace_back(col, row);
          continue;
        }
        found.accepted.emplace_back(col, row);
        out.ridge.at<std::uint8_t>(row, col) = kOn;
        out.height_mm.at<float>(row, col) = c.height_mm;
        out.point_mm.at<cv::Vec2f>(row, col) = c.point_mm;
        out.end_px.at<cv::Vec2f>(row, col) = c.end_px;
      }
    }
  });
  std::vector<cv::Point> rejected, ridge_pixels;
  for (const RowFinds& found : finds) {
    out.candidates += found.candidates;
    rejected.insert(rejected.end(), found.rejected.begin(), found.rejected.end());
    ridge_pixels.insert(ridge_pixels.end(), found.accepted.begin(), found.accepted.end());
  }
  out.accepted = static_cast<int>(ridge_pixels.size());
  link_gaps(rejected, out, params.link_gap_px, ridge_pixels);
  smooth_heights(out, SparseRidge(std::move(ridge_pixels), size.height),
                 params.smoothing_radius_px);
  return out;
}

}  // namespace horizon::pipeline
