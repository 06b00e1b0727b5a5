#include "horizon_sweep.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "plane_jacobian.hpp"
#include "rounding.hpp"
#include "zeroed_mat.hpp"

namespace horizon::pipeline::detail {
namespace {

constexpr double kSweepDegrees = 180.0 / CV_PI;
// Horizons below one degree are not kept (tan 1 degree): no bench lamp or
// useful relighting light is that low, and forgetting the ridges that far
// behind keeps the sweep's work to the pixels near them.
constexpr float kLowestTangent = 0.0174551F;

// The walk's state along one line, for either rule.
class LineState {
 public:
  explicit LineState(HorizonParams::Rule rule) : rule_(rule) {}

  void meet(const SweepRidge& ridge) {
    if (rule_ == HorizonParams::Rule::first_ridge)
      ridges_.clear();
    // A nearer ridge at least as high hides every farther, lower one for good.
    while (!ridges_.empty() && ridges_.back().height <= ridge.height)
      ridges_.pop_back();
    ridges_.push_back(ridge);
  }
  void stop() { ridges_.clear(); }
  bool empty() const { return ridges_.empty(); }

  // `toward` is the world direction of the walk; a ridge point behind the
  // pixel (the grown ridge pixels on the lamp's side) does not shadow it.
  // A ridge whose horizon has fallen below kLowestTangent is forgotten,
  // which keeps the per-pixel work to the few ridges that still matter.
  // `here` is the pixel's world position in float, as world_positions gives it.
  float elevation_deg(const cv::Vec2f& here, cv::Point2d toward) {
    // The steepest ridge by its tangent h / d, compared exactly (a product
    // of two floats is exact in double), and one atan2 for it: atan2 rises
    // with h / d, so this is the largest of every ridge's atan2, bit for
    // bit, at one arctangent per pixel instead of one per ridge.
    float best_height = 0.0F;
    float best_distance = 1.0F;
    for (size_t i = 0; i < ridges_.size();) {
      const SweepRidge& r = ridges_[i];
      const float dx = r.point[0] - here[0];
      const float dy = r.point[1] - here[1];
      const float d = std::sqrt(dx * dx + dy * dy);
      if (r.height < kLowestTangent * d) {
        ridges_.erase(ridges_.begin() + static_cast<std::ptrdiff_t>(i));
        continue;
      }
      if (dx * toward.x + dy * toward.y > 0.0 &&
          static_cast<double>(r.height) * best_distance > static_cast<double>(best_height) * d) {
        best_height = r.height;
        best_distance = d;
      }
      ++i;
    }
    if (best_height <= 0.0F)
      return 0.0F;
    return std::atan2(best_height, best_distance) * static_cast<float>(kSweepDegrees);
  }

 private:
  HorizonParams::Rule rule_;
  std::vector<SweepRidge> ridges_;  // farthest first
};

// Pixel step along the world direction of `azimuth` (its larger component 1),
// through the homography's Jacobian at the image centre.
cv::Point2d pixel_step(const cv::Matx33d& px_to_mm, cv::Size size, double azimuth_deg) {
  const double a = azimuth_deg / kSweepDegrees;
  const cv::Vec2d v = centre_jacobian(px_to_mm, size).inv() * cv::Vec2d(std::sin(a), std::cos(a));
  const double major = std::max(std::abs(v[0]), std::abs(v[1]));
  return {v[0] / major, v[1] / major};
}

// The lines of one sweep: line l meets, at its step i, the pixel whose
// major coordinate (along the walk) is `major(i)` and whose minor one is
// first + l + shift[i].
struct SweepLines {
  bool along_cols;  // the walk's major axis is the columns
  bool forward;     // the major coordinate grows along the walk
  int length;       // steps per line
  int first;
  std::vector<int> shift;
  int count;

  SweepLines(cv::Point2d step, cv::Size size)
      : along_cols(std::abs(step.x) >= std::abs(step.y)),
        forward((along_cols ? step.x : step.y) > 0),
        length(along_cols ? size.width : size.height) {
    const int across = along_cols ? size.height : size.width;
    const double slope = along_cols ? step.y : step.x;  // minor-axis shift per major step
    const int extra = static_cast<int>(std::ceil(std::abs(slope) * length));
    first = slope > 0 ? -extra : 0;
    count = across + extra;
    shift.resize(static_cast<size_t>(length));
    for (int i = 0; i < length; ++i)
      shift[static_cast<size_t>(i)] = round_half_away(slope * i);
  }
  int major(int i) const { return forward ? i : length - 1 - i; }
  // The minor coordinate moves the same way along every line (shift is
  // monotonic in i): +1, -1 or 0 (it never moves).
  int minor_direction() const {
    const int last = shift.empty() ? 0 : shift.back();
    return last > 0 ? 1 : (last < 0 ? -1 : 0);
  }
};

}  // namespace

// Every line parallel to the direction is walked from the lamp's side of the
// image away from it, so the nearest ridge toward the lamp is always the
// last one met. The pixels are visited in row order, each row in one
// direction, chosen so that every pixel's predecessor on its line comes
// first: each line meets its pixels in the same order as a walk along it,
// with the same result, while the images are read sequentially (a walk
// along a column or a diagonal touches a new cache line, and often a new
// page, at every step).
cv::Mat sweep_horizon(const DirectionEvents& e, const cv::Matx33d& px_to_mm,
                      const cv::Mat& world_mm, double azimuth_deg, HorizonParams::Rule rule) {
  const cv::Size size = e.valid.size();
  const cv::Point2d toward = pixel_step(px_to_mm, size, azimuth_deg);
  const cv::Point2d world(std::sin(azimuth_deg / kSweepDegrees),
                          std::cos(azimuth_deg / kSweepDegrees));
  // Written only where a ridge is in reach.
  cv::Mat out = zeroed_mat(size, CV_32FC1);
  // Walk away from the lamp: against `toward`.
  const SweepLines lines(-toward, size);
  std::vector<LineState> states(static_cast<size_t>(lines.count), LineState(rule));
  // Rows in the order the lines cross them: along the columns the row is the
  // minor coordinate, else the major one.
  const int row_direction = lines.along_cols ? lines.minor_direction() : (lines.forward ? 1 : -1);
  for (int n = 0; n < size.height; ++n) {
    const int row = row_direction >= 0 ? n : size.height - 1 - n;
    const std::uint8_t* valid = e.valid.ptr<std::uint8_t>(row);
    const std::uint8_t* opposing = e.opposing.ptr<std::uint8_t>(row);
    const cv::Vec2f* here = world_mm.ptr<cv::Vec2f>(row);
    float* horizon = out.ptr<float>(row);
    const int ridge_index = row * size.width;
    // Along the rows, the columns in the walk's order (a line may cross
    // several pixels of the row); else each line crosses the row once.
    const int row_step = lines.along_cols ? 0 : (lines.forward ? row : size.height - 1 - row);
    const int row_offset =
        lines.along_cols ? 0 : lines.first + lines.shift[static_cast<size_t>(row_step)];
    for (int i = 0; i < size.width; ++i) {
      const int col = lines.along_cols ? lines.major(i) : i;
      const int line = lines.along_cols ? row - lines.first - lines.shift[static_cast<size_t>(i)]
                                        : col - row_offset;
      LineState& state = states[static_cast<size_t>(line)];
      if (valid[col]) {
        state.meet(e.ridges.at(ridge_index + col));
      } else if (opposing[col]) {
        state.stop();
      }
      if (!state.empty())
        horizon[col] = state.elevation_deg(here[col], world);
    }
  }
  return out;
}

}  // namespace horizon::pipeline::detail
