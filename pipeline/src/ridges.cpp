#include "horizon/pipeline/ridges.hpp"

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "horizon/pipeline/geometry.hpp"

namespace horizon::pipeline {
namespace {

constexpr std::uint8_t kOn = 255;
constexpr double kMarchStep = 0.5;  // pixels; finer than a pixel so corners are not skipped

enum class State : std::uint8_t { unknown, lit, shadow };

// Shadow regions that hold cast shadow (an attached-only region casts nothing
// the walk could use), the lit pixels and the unknown ones, as one map.
class StateMap {
 public:
  explicit StateMap(const LampShadows& shadows) {
    cv::Mat labels;
    const int count = cv::connectedComponents(shadows.shadow, labels, 8, CV_32S);
    std::vector<bool> casts(static_cast<size_t>(count), false);
    for (int row = 0; row < labels.rows; ++row) {
      const int* label = labels.ptr<int>(row);
      const std::uint8_t* cast = shadows.cast.ptr<std::uint8_t>(row);
      for (int col = 0; col < labels.cols; ++col) {
        if (cast[col])
          casts[static_cast<size_t>(label[col])] = true;
      }
    }
    state_.create(labels.size(), CV_8UC1);
    cv::parallel_for_(cv::Range(0, labels.rows), [&](const cv::Range& rows) {
      for (int row = rows.start; row < rows.end; ++row) {
        const int* label = labels.ptr<int>(row);
        const std::uint8_t* valid = shadows.valid.ptr<std::uint8_t>(row);
        const std::uint8_t* shadow = shadows.shadow.ptr<std::uint8_t>(row);
        auto* out = state_.ptr<std::uint8_t>(row);
        for (int col = 0; col < labels.cols; ++col) {
          State s = State::unknown;
          if (shadow[col])
            s = casts[static_cast<size_t>(label[col])] ? State::shadow : State::lit;
          else if (valid[col])
            s = State::lit;
          out[col] = static_cast<std::uint8_t>(s);
        }
      }
    });
  }

  State at(double col, double row) const {
    const int c = static_cast<int>(std::lround(col));
    const int r = static_cast<int>(std::lround(row));
    if (c < 0 || r < 0 || c >= state_.cols || r >= state_.rows)
      return State::unknown;
    return static_cast<State>(state_.at<std::uint8_t>(r, c));
  }
  bool region(int col, int row) const { return at(col, row) == State::shadow; }
  cv::Size size() const { return state_.size(); }

 private:
  cv::Mat state_;
};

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

// Pixel-space unit vector toward the lamp at a pixel: the world direction to
// the lamp's foot point, mapped through the homography locally.
cv::Point2d toward_lamp_px(const cv::Matx33d& px_to_mm, const cv::Matx33d& mm_to_px,
                           const cv::Vec3d& lamp_mm, int col, int row) {
  const cv::Point2d p = pixel_to_world(px_to_mm, col, row);
  const cv::Point2d foot(lamp_mm[0], lamp_mm[1]);
  const cv::Point2d dir = foot - p;
  const double len = std::hypot(dir.x, dir.y);
  const cv::Point2d ahead = p + dir * (1.0 / std::max(len, 1e-9));  // 1 mm toward the lamp
  const cv::Point2d a = pixel_to_world(mm_to_px, ahead.x, ahead.y);
  const cv::Point2d v(a.x - col, a.y - row);
  const double n = std::hypot(v.x, v.y);
  return v * (1.0 / std::max(n, 1e-12));
}

struct Candidate {
  bool boundary = false;  // a shadow pixel whose neighbour toward the lamp is lit
  bool accepted = false;
  float height_mm = 0.0F;
  cv::Vec2f point_mm;
};

// The two-steps, far-end and aperture tests and the height for one pixel.
Candidate test_pixel(const StateMap& map, const cv::Matx33d& px_to_mm, const cv::Matx33d& mm_to_px,
                     const cv::Vec3d& lamp_mm, const RidgeParams& params, int col, int row) {
  Candidate c;
  if (!map.region(col, row))
    return c;
  const cv::Point2d u = toward_lamp_px(px_to_mm, mm_to_px, lamp_mm, col, row);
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
  c.accepted = true;
  return c;
}

// Rejected boundary pixels between ridge pixels on both sides within the gap
// are linked into the ridge, with the mean height and point of the closest
// such pair (the ridge the gap interrupts, not a nearby one).
void link_gaps(const cv::Mat& boundary, LampRidges& out, int gap) {
  const cv::Mat ridge = out.ridge.clone();
  std::vector<cv::Point> near;
  std::vector<cv::Point> rejected;
  cv::findNonZero(boundary & ~ridge, rejected);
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
    out.height_mm.at<float>(row, col) =
        0.5F * (out.height_mm.at<float>(a) + out.height_mm.at<float>(b));
    out.point_mm.at<cv::Vec2f>(row, col) =
        0.5F * (out.point_mm.at<cv::Vec2f>(a) + out.point_mm.at<cv::Vec2f>(b));
    out.ridge.at<std::uint8_t>(row, col) = kOn;
    ++out.accepted;
  }
}

// Low-pass filter of the heights along each ridge: the mean over the pixels of
// the same connected ridge within the radius.
void smooth_heights(LampRidges& out, double radius) {
  cv::Mat labels;
  cv::connectedComponents(out.ridge, labels, 8, CV_32S);
  const cv::Mat heights = out.height_mm.clone();
  const int reach = static_cast<int>(std::floor(radius));
  std::vector<cv::Point> pixels;
  cv::findNonZero(out.ridge, pixels);
  for (const cv::Point& here : pixels) {
    const int row = here.y, col = here.x;
    const int label = labels.at<int>(row, col);
    double sum = 0.0;
    int n = 0;
    for (int dr = -reach; dr <= reach; ++dr) {
      for (int dc = -reach; dc <= reach; ++dc) {
        const int r = row + dr, c = col + dc;
        if (dr * dr + dc * dc > radius * radius || r < 0 || c < 0 || r >= labels.rows ||
            c >= labels.cols || labels.at<int>(r, c) != label)
          continue;
        sum += heights.at<float>(r, c);
        ++n;
      }
    }
    out.height_mm.at<float>(row, col) = static_cast<float>(sum / n);
  }
}

}  // namespace

LampRidges find_ridges(const LampShadows& shadows, const cv::Vec3d& lamp_mm,
                       const cv::Matx33d& px_to_mm, const RidgeParams& params) {
  const StateMap map(shadows);
  const cv::Size size = map.size();
  const cv::Matx33d mm_to_px = px_to_mm.inv();
  LampRidges out;
  out.ridge = cv::Mat::zeros(size, CV_8UC1);
  out.height_mm = cv::Mat::zeros(size, CV_32FC1);
  out.point_mm = cv::Mat::zeros(size, CV_32FC2);
  cv::Mat boundary = cv::Mat::zeros(size, CV_8UC1);
  cv::parallel_for_(cv::Range(0, size.height), [&](const cv::Range& rows) {
    for (int row = rows.start; row < rows.end; ++row) {
      for (int col = 0; col < size.width; ++col) {
        const Candidate c = test_pixel(map, px_to_mm, mm_to_px, lamp_mm, params, col, row);
        if (!c.boundary)
          continue;
        boundary.at<std::uint8_t>(row, col) = kOn;
        if (!c.accepted)
          continue;
        out.ridge.at<std::uint8_t>(row, col) = kOn;
        out.height_mm.at<float>(row, col) = c.height_mm;
        out.point_mm.at<cv::Vec2f>(row, col) = c.point_mm;
      }
    }
  });
  out.candidates = cv::countNonZero(boundary);
  out.accepted = cv::countNonZero(out.ridge);
  link_gaps(boundary, out, params.link_gap_px);
  smooth_heights(out, params.smoothing_radius_px);
  return out;
}

}  // namespace horizon::pipeline
