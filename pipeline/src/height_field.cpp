#include "horizon/pipeline/height_field.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <vector>

#include "horizon/pipeline/geometry.hpp"
#include "normal_slopes.hpp"
#include "plane_jacobian.hpp"
#include "poisson_dct.hpp"

namespace horizon::pipeline {
namespace {

// h[high] - h[low] >= drop: a ridge's edge over its far end, or over a pixel
// of its shadow's run; while broken, held as (h[high] - h[low] - drop)^2.
// Indices into the row-major grid.
struct Pair {
  int high;
  int low;
  float drop;
};

// The pixel steps' slopes and weights: `right` between (r, c) and (r, c + 1),
// `down` between (r, c) and (r + 1, c); the last column's and row's are 0.
struct Steps {
  cv::Mat right, right_weight, down, down_weight;  // CV_32FC1
};

// cos 60 degrees: a steeper normal is a wall's or a mixed pixel's.
constexpr float kWallCosine = 0.5f;

// The median residual of the normals' fit over the pixels with a normal.
float typical_residual(const NormalMaps& normals) {
  if (normals.residual.empty() || normals.residual.size() != normals.normals.size())
    return 0.0f;
  std::vector<float> values;
  values.reserve(normals.residual.total() / 16 + 1);
  // Every 4th pixel of every 4th row is plenty for a median.
  for (int r = 0; r < normals.residual.rows; r += 4) {
    const float* residual = normals.residual.ptr<float>(r);
    const auto* valid = normals.valid.empty() ? nullptr : normals.valid.ptr<std::uint8_t>(r);
    for (int c = 0; c < normals.residual.cols; c += 4) {
      if ((valid == nullptr || valid[c] != 0) && std::isfinite(residual[c]))
        values.push_back(residual[c]);
    }
  }
  if (values.empty())
    return 0.0f;
  const auto middle = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  return *middle;
}

// A residual this many times the typical one halves a normal's trust.
constexpr float kResidualScale = 3.0f;

Steps pixel_steps(const NormalMaps& normals, const cv::Matx33d& px_to_mm, double untrusted) {
  const cv::Matx22d j = detail::centre_jacobian(px_to_mm, normals.normals.size());
  const detail::PixelGradients g = detail::pixel_gradients(normals.normals, normals.valid, j);
  const cv::Size size = normals.normals.size();
  Steps s{cv::Mat::zeros(size, CV_32FC1), cv::Mat::zeros(size, CV_32FC1),
          cv::Mat::zeros(size, CV_32FC1), cv::Mat::zeros(size, CV_32FC1)};
  // A step is trusted only between two trusted normals: one side of a wall
  // (a mixed pixel, a normal steeper than kWallCosine) says nothing of the
  // step's size, and a slope it would impose on its flat neighbours is what
  // bends the ground around tall objects.
  // And a normal whose fit left a residual well above the image's typical
  // one (a shadow the detection missed darkening one lamp, a glint) is
  // trusted less, smoothly: on textured ground beside an object such normals
  // lean away from it, and integrated they dig a moat around it.
  const float typical = typical_residual(normals);
  cv::Mat trusted(size, CV_32FC1);
  cv::parallel_for_(cv::Range(0, size.height), [&](const cv::Range& rows) {
    for (int r = rows.start; r < rows.end; ++r) {
      const auto* n = normals.normals.ptr<cv::Vec3f>(r);
      const float* w = g.weight.ptr<float>(r);
      const float* residual = normals.residual.empty() ? nullptr : normals.residual.ptr<float>(r);
      auto* t = trusted.ptr<float>(r);
      for (int c = 0; c < size.width; ++c) {
        t[c] = w[c] > 0.0f && n[c][2] >= kWallCosine ? 1.0f : 0.0f;
        if (residual != nullptr && typical > 0.0f && t[c] > 0.0f) {
          const float excess = residual[c] / (kResidualScale * typical);
          t[c] = 1.0f / (1.0f + excess * excess);
        }
      }
    }
  });
  const auto weight = [&](float ta, float tb) {
    return std::max(std::min(ta, tb), static_cast<float>(untrusted));
  };
  cv::parallel_for_(cv::Range(0, size.height), [&](const cv::Range& rows) {
    for (int r = rows.start; r < rows.end; ++r) {
      const float* gc = g.per_col.ptr<float>(r);
      const float* gr = g.per_row.ptr<float>(r);
      const float* w = g.weight.ptr<float>(r);
      const float* gr_next = g.per_row.ptr<float>(std::min(r + 1, size.height - 1));
      const float* w_next = g.weight.ptr<float>(std::min(r + 1, size.height - 1));
      const float* t = trusted.ptr<float>(r);
      const float* t_next = trusted.ptr<float>(std::min(r + 1, size.height - 1));
      auto* right = s.right.ptr<float>(r);
      auto* right_w = s.right_weight.ptr<float>(r);
      auto* down = s.down.ptr<float>(r);
      auto* down_w = s.down_weight.ptr<float>(r);
      for (int c = 0; c + 1 < size.width; ++c) {
        right[c] = detail::edge(gc[c], gc[c + 1], w[c], w[c + 1]);
        right_w[c] = weight(t[c], t[c + 1]);
      }
      if (r + 1 < size.height) {
        for (int c = 0; c < size.width; ++c) {
          down[c] = detail::edge(gr[c], gr_next[c], w[c], w_next[c]);
          down_w[c] = weight(t[c], t_next[c]);
        }
      }
    }
  });
  return s;
}

int clamp_index(double v, int n) {
  return std::clamp(static_cast<int>(std::lround(v)), 0, n - 1);
}

// A ridge pixel and its lit neighbour toward the lamp may straddle a wall:
// the normals on either side (the top, the ground) say nothing of the step,
// so their pixel steps between the two are cut (weight 0: even a weak pull
// across a 3 mm step lifts the ground beside it into a ramp) and
// the ridge's height alone says how tall it is.
void cut_steps(Steps& steps, int col, int row, double ux, double uy) {
  const int dc = ux > 0.38 ? 1 : (ux < -0.38 ? -1 : 0);  // sin 22.5 degrees: toward the lamp
  const int dr = uy > 0.38 ? 1 : (uy < -0.38 ? -1 : 0);
  const cv::Size size = steps.right.size();
  if (dc != 0 && col + dc >= 0 && col + dc < size.width)
    steps.right_weight.at<float>(row, dc > 0 ? col : col - 1) = 0.0f;
  if (dr != 0 && row + dr >= 0 && row + dr < size.height)
    steps.down_weight.at<float>(dr > 0 ? row : row - 1, col) = 0.0f;
}

// One ridge pixel's evidence. The occluding edge is on the lit side, toward
// the lamp, but which pixel holds the top depends on how the shadow's edge
// fell on the pixel grid (a mixed pixel, a shadow grown by a pixel): each
// round takes the highest of the first few lit pixels toward the lamp.
struct RidgeEvidence {
  std::array<int, 3> toward_lamp{};  // pixels 1, 2, 3 steps toward the lamp
  int candidates = 0;
  int far = 0;     // the shadow's far end
  float drop = 0;  // the ridge's height over it
  std::size_t first_bound = 0, end_bound = 0;
};

// A pixel of the ridge's shadow run and how far below the edge the ray over
// the edge passes it.
struct Bound {
  int low;
  float drop;
};

struct Evidence {
  std::vector<RidgeEvidence> ridges;
  std::vector<Bound> bounds;
  int denied = 0;  // ridges the lamps' light denied
};

// A ridge taller than this many times its lowest cap (and the slack) is denied.
constexpr float kDeniedFactor = 1.5f;

// What the lamps saw beyond the ridges: a ridge height read from a shadow
// that was not one (a dark polished face, a merged shadow) would raise its
// edge far above what every other lamp's light shows. From a candidate edge
// pixel, away from each lamp, the first pixel that lamp lit past the pixel's
// own shadow caps the edge's height over the surface around the object (the
// ray to it passes over the edge). Caps only deny misread ridges
// (denied()): held in the fit as bounds, their pixel-rounded runs measured
// worse on textured ground than without them.
class LitViews {
 public:
  LitViews(const std::vector<LampShadows>& shadows, const std::vector<cv::Vec3d>& lamps_mm,
           const cv::Matx33d& px_to_mm)
      : shadows_(shadows),
        lamps_mm_(lamps_mm),
        px_to_mm_(px_to_mm),
        slack_mm_(2.0 * std::sqrt(std::abs(
                            cv::determinant(detail::plane_jacobian(px_to_mm, 0.0, 0.0))))) {}

  // Two pixels' worth of height at 45 degrees: the shadow lengths behind a
  // ridge and its caps are each read to about a pixel.
  double slack_mm() const { return slack_mm_; }

  // The lowest cap of the pixel over every lamp; infinity when none caps it.
  float lowest_cap(int pixel, cv::Size size) const {
    const int col = pixel % size.width, row = pixel / size.width;
    const cv::Point2d at = pixel_to_world(px_to_mm_, col, row);
    float lowest = std::numeric_limits<float>::infinity();
    for (std::size_t k = 0; k < shadows_.size(); ++k) {
      const cv::Vec3d& lamp = lamps_mm_[k];
      const cv::Point2d toward = detail::toward_lamp_px(px_to_mm_, lamp, col, row);
      if (toward.x == 0.0 && toward.y == 0.0)
        continue;  // right under the lamp
      const LampShadows& view = shadows_[k];
      for (int step = 1; step <= kMaxSteps; ++step) {
        const int c = static_cast<int>(std::lround(col - toward.x * step));
        const int r = static_cast<int>(std::lround(row - toward.y * step));
        if (c < 0 || r < 0 || c >= size.width || r >= size.height)
          break;
        if (view.valid.at<std::uint8_t>(r, c) == 0)
          break;  // unknown: no evidence either way
        if (view.shadow.at<std::uint8_t>(r, c) != 0)
          continue;
        if (step > 1) {  // past a shadow: on the surface around, comparable to a far end
          const cv::Point2d lit = pixel_to_world(px_to_mm_, c, r);
          // Where the shadow ended is only known to lie before the lit
          // pixel: a pixel more of run keeps the cap above the truth.
          const double run = std::hypot(lit.x - at.x, lit.y - at.y) * (step + 1.0) / step;
          const double to_lamp = std::hypot(lamp[0] - lit.x, lamp[1] - lit.y);
          lowest = std::min(lowest, static_cast<float>(run * lamp[2] / to_lamp));
        }
        break;
      }
    }
    return lowest;
  }

 private:
  static constexpr int kMaxSteps = 2000;
  const std::vector<LampShadows>& shadows_;
  const std::vector<cv::Vec3d>& lamps_mm_;
  cv::Matx33d px_to_mm_;
  double slack_mm_;
};

// The bounds of a shadow run are kept to its first pixels: that is where
// the normals cannot show the wall the bounds stand up, and a run misread
// (a dark polished face taken for shadow, 25 mm long) would otherwise hold
// its far end 25 mm below the plane.
constexpr int kBoundedSteps = 8;

// Whether the lamps' light denies a ridge's height at every candidate edge:
// some lamp under which the candidate cast a shadow lit the surface past it,
// which caps the candidate far below the ridge's height (over that surface,
// as the ridge's height is over its far end). Both figures are shadow
// lengths read to a pixel or so, hence the factor and the slack; a corner's
// ridge (its occluder low on a vertical edge) is lower than its caps and
// never denied.
bool denied(const RidgeEvidence& ridge, const LitViews& views, cv::Size size) {
  for (int k = 0; k < ridge.candidates; ++k) {
    const float lowest = views.lowest_cap(ridge.toward_lamp[static_cast<std::size_t>(k)], size);
    if (!(ridge.drop > kDeniedFactor * lowest + views.slack_mm()))
      return false;
  }
  return true;
}

// Every ridge pixel's height over its far end, and the bounds of its run.
void add_ridges(const LampRidges& ridges, const LitViews& views, Steps& steps, Evidence& evidence) {
  const cv::Size size = ridges.ridge.size();
  const auto index = [&](double col, double row) {
    return clamp_index(row, size.height) * size.width + clamp_index(col, size.width);
  };
  for (int row = 0; row < size.height; ++row) {
    const auto* on = ridges.ridge.ptr<std::uint8_t>(row);
    for (int col = 0; col < size.width; ++col) {
      if (on[col] == 0)
        continue;
      const cv::Vec2f end = ridges.end_px.at<cv::Vec2f>(row, col);
      const float height = ridges.height_mm.at<float>(row, col);
      const double dx = end[0] - col, dy = end[1] - row;
      const double length = std::hypot(dx, dy);
      if (!(length > 0.0) || !(height > 0.0f))
        continue;
      const double ux = dx / length, uy = dy / length;  // away from the lamp
      RidgeEvidence ridge;
      ridge.far = index(end[0], end[1]);
      ridge.drop = height;
      const int self = index(col, row);
      for (int step = 1; step <= static_cast<int>(ridge.toward_lamp.size()); ++step) {
        const int at = index(col - ux * step, row - uy * step);
        if (at != self && at != ridge.far)
          ridge.toward_lamp[static_cast<std::size_t>(ridge.candidates++)] = at;
      }
      if (ridge.candidates == 0)
        continue;
      cut_steps(steps, col, row, -ux, -uy);
      ridge.first_bound = evidence.bounds.size();
      int last = -1;
      const double run = length + 0.5;  // from the edge to the far end, in pixels
      const int bounded = std::min(static_cast<int>(length), kBoundedSteps);
      for (int step = 0; step < bounded; ++step) {
        const int low = index(col + ux * step, row + uy * step);
        if (low == last || low == ridge.far)
          continue;
        last = low;
        evidence.bounds.push_back({low, static_cast<float>(height * (step + 0.5) / run)});
      }
      ridge.end_bound = evidence.bounds.size();
      if (denied(ridge, views, size)) {
        // A misread: drop the ridge and all it brought.
        evidence.bounds.resize(ridge.first_bound);
        ++evidence.denied;
        continue;
      }
      evidence.ridges.push_back(ridge);
    }
  }
}

int occluding_pixel(const RidgeEvidence& ridge, const float* h) {
  int best = ridge.toward_lamp[0];
  for (int k = 1; k < ridge.candidates; ++k) {
    const int at = ridge.toward_lamp[static_cast<std::size_t>(k)];
    if (h[at] > h[best])
      best = at;
  }
  return best;
}

// The pairs of one round at the heights `x`: each ridge's height over its far
// end from its occluding pixel, and the bounds its shadow run breaks.
struct RoundPairs {
  std::vector<Pair> anchors, held;
};

RoundPairs pairs_at(const Evidence& evidence, const cv::Mat& x, bool with_bounds) {
  RoundPairs out;
  const auto* h = x.ptr<float>();
  out.anchors.reserve(evidence.ridges.size());
  for (const RidgeEvidence& ridge : evidence.ridges) {
    const int high = occluding_pixel(ridge, h);
    if (!with_bounds || h[high] - h[ridge.far] < ridge.drop)
      out.anchors.push_back({high, ridge.far, ridge.drop});
    if (!with_bounds)
      continue;
    for (std::size_t b = ridge.first_bound; b < ridge.end_bound; ++b) {
      const Bound& bound = evidence.bounds[b];
      if (bound.low != high && h[high] - h[bound.low] < bound.drop)
        out.held.push_back({high, bound.low, bound.drop});
    }
  }
  return out;
}

// The normal equations of the fit, applied without forming the matrix.
class System {
 public:
  System(Steps steps, double pair_weight) : steps_(std::move(steps)), pair_weight_(pair_weight) {}

  cv::Size size() const { return steps_.right.size(); }
  void set_pairs(RoundPairs pairs) {
    anchors_ = std::move(pairs.anchors);
    held_ = std::move(pairs.held);
  }

  // out = A x (out and x CV_32FC1 of the grid's size).
  void apply(const cv::Mat& x, cv::Mat& out) const {
    const cv::Size s = size();
    cv::parallel_for_(cv::Range(0, s.height), [&](const cv::Range& rows) {
      for (int r = rows.start; r < rows.end; ++r) {
        const float* xr = x.ptr<float>(r);
        const float* up = x.ptr<float>(std::max(r - 1, 0));
        const float* below = x.ptr<float>(std::min(r + 1, s.height - 1));
        const float* wr = steps_.right_weight.ptr<float>(r);
        const float* wd = steps_.down_weight.ptr<float>(r);
        const float* wu = steps_.down_weight.ptr<float>(std::max(r - 1, 0));
        auto* o = out.ptr<float>(r);
        for (int c = 0; c < s.width; ++c) {
          double v = kScreen * xr[c];
          if (c + 1 < s.width)
            v += wr[c] * (xr[c] - xr[c + 1]);
          if (c > 0)
            v += wr[c - 1] * (xr[c] - xr[c - 1]);
          if (r + 1 < s.height)
            v += wd[c] * (xr[c] - below[c]);
          if (r > 0)
            v += wu[c] * (xr[c] - up[c]);
          o[c] = static_cast<float>(v);
        }
      }
    });
    auto* o = out.ptr<float>();
    const auto* xv = x.ptr<float>();
    const auto k = static_cast<float>(pair_weight_);
    for (const std::vector<Pair>* pairs : {&anchors_, &held_}) {
      for (const Pair& p : *pairs) {
        const float d = k * (xv[p.high] - xv[p.low]);
        o[p.high] += d;
        o[p.low] -= d;
      }
    }
  }

  cv::Mat right_hand_side() const {
    const cv::Size s = size();
    cv::Mat b(s, CV_32FC1);
    cv::parallel_for_(cv::Range(0, s.height), [&](const cv::Range& rows) {
      for (int r = rows.start; r < rows.end; ++r) {
        const float* gr = steps_.right.ptr<float>(r);
        const float* wr = steps_.right_weight.ptr<float>(r);
        const float* gd = steps_.down.ptr<float>(r);
        const float* wd = steps_.down_weight.ptr<float>(r);
        const float* gu = steps_.down.ptr<float>(std::max(r - 1, 0));
        const float* wu = steps_.down_weight.ptr<float>(std::max(r - 1, 0));
        auto* o = b.ptr<float>(r);
        for (int c = 0; c < s.width; ++c) {
          double v = 0.0;
          if (c + 1 < s.width)
            v -= wr[c] * gr[c];
          if (c > 0)
            v += wr[c - 1] * gr[c - 1];
          if (r + 1 < s.height)
            v -= wd[c] * gd[c];
          if (r > 0)
            v += wu[c] * gu[c];
          o[c] = static_cast<float>(v);
        }
      }
    });
    auto* o = b.ptr<float>();
    const auto k = static_cast<float>(pair_weight_);
    for (const std::vector<Pair>* pairs : {&anchors_, &held_}) {
      for (const Pair& p : *pairs) {
        o[p.high] += k * p.drop;
        o[p.low] -= k * p.drop;
      }
    }
    return b;
  }

 private:
  // Keeps the matrix definite (the fit fixes heights only up to a constant).
  static constexpr double kScreen = 1e-6;
  Steps steps_;
  std::vector<Pair> anchors_;
  std::vector<Pair> held_;
  double pair_weight_;
};

// z = M^-1 r, M the unit-weight grid Laplacian (Neumann) on a padded grid:
// the shape of the steps' part of A, inverted by DCT.
class Preconditioner {
 public:
  explicit Preconditioner(cv::Size size)
      : size_(size),
        padded_(cv::Size(detail::even_fast_size(size.width), detail::even_fast_size(size.height)),
                CV_32FC1) {}

  void apply(const cv::Mat& r, cv::Mat& z) {
    padded_.setTo(0.0f);
    cv::Mat inside = padded_(cv::Rect(cv::Point(0, 0), size_));
    cv::multiply(r, -1.0, inside);
    detail::solve_poisson_neumann(padded_, kScreen);
    padded_(cv::Rect(cv::Point(0, 0), size_)).copyTo(z);
  }

 private:
  // Stands in for the pairs' stiffness, which the transform cannot hold.
  static constexpr double kScreen = 1e-4;
  cv::Size size_;
  cv::Mat padded_;
};

// Preconditioned conjugate gradients from `x`; returns the steps taken.
int solve(const System& system, const cv::Mat& b, cv::Mat& x, const HeightFieldParams& params) {
  Preconditioner pre(system.size());
  cv::Mat ax(system.size(), CV_32FC1), r, z, p, ap(system.size(), CV_32FC1);
  system.apply(x, ax);
  r = b - ax;
  const double b_norm = std::max(cv::norm(b), 1e-12);
  pre.apply(r, z);
  p = z.clone();
  double rz = r.dot(z);
  int steps = 0;
  while (steps < params.max_iterations && cv::norm(r) > params.tolerance * b_norm) {
    system.apply(p, ap);
    const double pap = p.dot(ap);
    if (!(pap > 0.0))
      break;
    const double alpha = rz / pap;
    cv::scaleAdd(p, alpha, x, x);
    cv::scaleAdd(ap, -alpha, r, r);
    pre.apply(r, z);
    const double rz_next = r.dot(z);
    cv::scaleAdd(p, rz_next / rz, z, p);
    rz = rz_next;
    ++steps;
  }
  return steps;
}

// The surface the shadows fall on is the plane z = 0: a plane fitted to the
// shadows' far ends, robustly (far ends on a lower object's top, or misread,
// are dropped by their residual), is subtracted. Slopes the normals get
// slightly wrong (a field estimated without a white reference, a tilted
// ground) integrate to a tilt over the whole image; the shadows do not.
void set_datum(cv::Mat& height, const std::vector<RidgeEvidence>& ridges) {
  if (ridges.size() < 3) {
    height -= cv::mean(height)[0];
    return;
  }
  const int cols = height.cols;
  const auto* h = height.ptr<float>();
  std::vector<int> kept;
  kept.reserve(ridges.size());
  for (const RidgeEvidence& ridge : ridges)
    kept.push_back(ridge.far);
  cv::Vec3d plane(0, 0, 0);  // h = a + b col + c row
  for (int round = 0; round < 4 && kept.size() >= 3; ++round) {
    cv::Matx33d normal = cv::Matx33d::zeros();
    cv::Vec3d rhs(0, 0, 0);
    for (const int at : kept) {
      const cv::Vec3d v(1.0, at % cols, at / cols);
      normal += v * v.t();
      rhs += v * static_cast<double>(h[at]);
    }
    if (!cv::solve(normal, rhs, plane, cv::DECOMP_CHOLESKY))
      break;
    std::vector<double> residual;
    residual.reserve(kept.size());
    for (const int at : kept)
      residual.push_back(std::abs(h[at] - plane.dot(cv::Vec3d(1.0, at % cols, at / cols))));
    std::vector<double> sorted = residual;
    const auto middle = sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2);
    std::nth_element(sorted.begin(), middle, sorted.end());
    const double limit = 3.0 * 1.4826 * *middle + 1e-6;
    std::vector<int> inliers;
    for (std::size_t k = 0; k < kept.size(); ++k) {
      if (residual[k] <= limit)
        inliers.push_back(kept[k]);
    }
    kept = std::move(inliers);
  }
  cv::parallel_for_(cv::Range(0, height.rows), [&](const cv::Range& rows) {
    for (int r = rows.start; r < rows.end; ++r) {
      auto* row = height.ptr<float>(r);
      for (int c = 0; c < cols; ++c)
        row[c] -= static_cast<float>(plane[0] + plane[1] * c + plane[2] * r);
    }
  });
}

}  // namespace

namespace {

// The coarse levels: conjugate gradients fix a block's height, held only by
// its ridges, slowly (the preconditioner knows the grid, not the ridges),
// and each solve of the active sets costs 100-200 steps at any size. The
// half-size level, itself started from a quarter size, settles the active
// sets and the low frequencies; a level started from it refines with
// kRefiningRounds solves of at most kRefiningIterations steps (measured at
// 1600 x 1200: 5.5 s against 17.6 s for full solves, the same IoU within
// 0.01 on tall-boxes, small-objects and grooves). Levels stop below
// kCoarsestPx.
constexpr int kCoarsestPx = 160;
constexpr int kRefiningRounds = 2;
constexpr int kRefiningIterations = 60;

cv::Mat half_mask(const cv::Mat& mask) {
  // A coarse pixel is set when any of its fine pixels is: a thin shadow or
  // an invalid pixel stays seen.
  cv::Mat out;
  cv::resize(mask, out, cv::Size((mask.cols + 1) / 2, (mask.rows + 1) / 2), 0, 0, cv::INTER_AREA);
  return out > 0;
}

cv::Mat half_all(const cv::Mat& mask) {  // set only when all four are
  cv::Mat out;
  cv::resize(mask, out, cv::Size((mask.cols + 1) / 2, (mask.rows + 1) / 2), 0, 0, cv::INTER_AREA);
  return out >= 255;
}

NormalMaps half_normals(const NormalMaps& normals) {
  NormalMaps out;
  const cv::Size size((normals.normals.cols + 1) / 2, (normals.normals.rows + 1) / 2);
  cv::resize(normals.normals, out.normals, size, 0, 0, cv::INTER_AREA);
  out.valid = normals.valid.empty() ? cv::Mat() : half_all(normals.valid);
  if (!normals.residual.empty())
    cv::resize(normals.residual, out.residual, size, 0, 0, cv::INTER_AREA);
  return out;
}

LampShadows half_shadows(const LampShadows& shadows) {
  LampShadows out;
  out.shadow = half_mask(shadows.shadow);
  out.valid = half_all(shadows.valid);
  return out;
}

// Each fine ridge pixel onto the coarse one holding it (the taller ridge
// where two fall together), its far end halved.
LampRidges half_ridges(const LampRidges& ridges) {
  const cv::Size size((ridges.ridge.cols + 1) / 2, (ridges.ridge.rows + 1) / 2);
  LampRidges out;
  out.ridge = cv::Mat::zeros(size, CV_8UC1);
  out.height_mm = cv::Mat::zeros(size, CV_32FC1);
  out.end_px = cv::Mat::zeros(size, CV_32FC2);
  for (int row = 0; row < ridges.ridge.rows; ++row) {
    const auto* on = ridges.ridge.ptr<std::uint8_t>(row);
    for (int col = 0; col < ridges.ridge.cols; ++col) {
      if (on[col] == 0)
        continue;
      const float height = ridges.height_mm.at<float>(row, col);
      float& kept = out.height_mm.at<float>(row / 2, col / 2);
      if (height <= kept)
        continue;
      kept = height;
      out.ridge.at<std::uint8_t>(row / 2, col / 2) = 255;
      const cv::Vec2f end = ridges.end_px.at<cv::Vec2f>(row, col);
      // Pixel centres: fine c lies at coarse (c - 0.5) / 2.
      out.end_px.at<cv::Vec2f>(row / 2, col / 2) =
          cv::Vec2f((end[0] - 0.5f) * 0.5f, (end[1] - 0.5f) * 0.5f);
    }
  }
  return out;
}

// The homography of the half-size grid: coarse pixel c is fine 2c + 0.5.
cv::Matx33d half_homography(const cv::Matx33d& px_to_mm) {
  return px_to_mm * cv::Matx33d(2.0, 0.0, 0.5, 0.0, 2.0, 0.5, 0.0, 0.0, 1.0);
}

HeightField fit_level(const NormalMaps& normals, const std::vector<LampRidges>& ridges,
                      const std::vector<LampShadows>& shadows,
                      const std::vector<cv::Vec3d>& lamps_mm, const cv::Matx33d& px_to_mm,
                      const HeightFieldParams& params) {
  const cv::Size size = normals.normals.size();
  cv::Mat x = cv::Mat::zeros(size, CV_32FC1);
  bool started = false;  // from a coarse level's heights, which settle the active sets
  if (std::min(size.width, size.height) >= 2 * kCoarsestPx) {
    std::vector<LampRidges> coarse_ridges;
    for (const LampRidges& lamp : ridges)
      coarse_ridges.push_back(half_ridges(lamp));
    std::vector<LampShadows> coarse_shadows;
    for (const LampShadows& view : shadows)
      coarse_shadows.push_back(half_shadows(view));
    const HeightField coarse = fit_level(half_normals(normals), coarse_ridges, coarse_shadows,
                                         lamps_mm, half_homography(px_to_mm), params);
    cv::resize(coarse.height_mm, x, size, 0, 0, cv::INTER_LINEAR);
    started = true;
  }
  Steps steps = pixel_steps(normals, px_to_mm, params.untrusted_step_weight);
  const LitViews views(shadows, lamps_mm, px_to_mm);
  Evidence evidence;
  for (const LampRidges& lamp : ridges)
    add_ridges(lamp, views, steps, evidence);
  HeightField out;
  out.anchors = static_cast<int>(evidence.ridges.size());
  out.denied = evidence.denied;
  out.bounds = static_cast<int>(evidence.bounds.size());
  System system(std::move(steps), params.shadow_weight);
  // Started from a coarse level, the active sets are nearly settled and the
  // heights need only their detail: fewer rounds and steps.
  HeightFieldParams level = params;
  if (started) {
    level.rounds = std::min(params.rounds, kRefiningRounds);
    level.max_iterations = std::min(params.max_iterations, kRefiningIterations);
  }
  RoundPairs pairs;
  for (int round = 0; round < std::max(level.rounds, 1); ++round) {
    pairs = pairs_at(evidence, x, started || round > 0);
    out.held = static_cast<int>(pairs.held.size());
    system.set_pairs(pairs);
    out.iterations += solve(system, system.right_hand_side(), x, level);
  }
  set_datum(x, evidence.ridges);
  out.height_mm = x;
  return out;
}

}  // namespace

HeightField fit_height_field(const NormalMaps& normals, const std::vector<LampRidges>& ridges,
                             const std::vector<LampShadows>& shadows,
                             const std::vector<cv::Vec3d>& lamps_mm, const cv::Matx33d& px_to_mm,
                             const HeightFieldParams& params) {
  const cv::Size size = normals.normals.size();
  if (normals.normals.type() != CV_32FC3 || size.empty())
    throw std::invalid_argument("fit_height_field needs a non-empty CV_32FC3 normal map");
  if (shadows.size() != lamps_mm.size())
    throw std::invalid_argument("fit_height_field needs one position per lamp's shadows");
  for (const LampShadows& view : shadows) {
    if (view.shadow.size() != size || view.valid.size() != size)
      throw std::invalid_argument("fit_height_field: shadows and normals differ in size");
  }
  for (const LampRidges& lamp : ridges) {
    if (lamp.ridge.size() != size || lamp.end_px.size() != size || lamp.height_mm.size() != size)
      throw std::invalid_argument("fit_height_field: ridges and normals differ in size");
  }
  return fit_level(normals, ridges, shadows, lamps_mm, px_to_mm, params);
}

}  // namespace horizon::pipeline
