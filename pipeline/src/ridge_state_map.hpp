#pragma once

// The ridges' view of one lamp's shadows (ridges.cpp): every pixel lit, in a
// shadow region that holds cast shadow, or unknown.

#include <cstdint>
#include <opencv2/core.hpp>

#include "horizon/pipeline/shadows.hpp"
#include "rounding.hpp"

namespace horizon::pipeline::detail {

enum class RidgeState : std::uint8_t { unknown, lit, shadow };

// Shadow regions (8-connected components of the shadow mask) that hold cast
// shadow, the lit pixels and the unknown ones, as one map. A region without
// cast pixels is attached-only: it casts nothing the walk could use, so it is
// lit for the walk.
class RidgeStateMap {
 public:
  explicit RidgeStateMap(const LampShadows& shadows);

  RidgeState at(double col, double row) const {
    const int c = round_half_away(col);
    const int r = round_half_away(row);
    if (c < 0 || r < 0 || c >= state_.cols || r >= state_.rows)
      return RidgeState::unknown;
    return static_cast<RidgeState>(state_.at<std::uint8_t>(r, c));
  }
  bool region(int col, int row) const {
    return state_.at<std::uint8_t>(row, col) == code(RidgeState::shadow);
  }
  const std::uint8_t* row_states(int row) const { return state_.ptr<std::uint8_t>(row); }
  // Whether any of the 8 neighbours of an inner or border pixel is lit.
  bool lit_neighbour(int col, int row) const {
    const int r0 = std::max(row - 1, 0), r1 = std::min(row + 1, state_.rows - 1);
    const int c0 = std::max(col - 1, 0), c1 = std::min(col + 1, state_.cols - 1);
    for (int r = r0; r <= r1; ++r) {
      const std::uint8_t* states = state_.ptr<std::uint8_t>(r);
      for (int c = c0; c <= c1; ++c) {
        if (states[c] == code(RidgeState::lit))
          return true;
      }
    }
    return false;
  }
  cv::Size size() const { return state_.size(); }
  static constexpr std::uint8_t code(RidgeState s) { return static_cast<std::uint8_t>(s); }

 private:
  cv::Mat state_;
};

}  // namespace horizon::pipeline::detail
