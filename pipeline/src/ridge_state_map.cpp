#include "ridge_state_map.hpp"

#include <vector>

namespace horizon::pipeline::detail {
namespace {

// In shadow but not cast: lit or shadow, decided by the fill below.
constexpr std::uint8_t kUndecided = 3;

// Shadow pixels that are not cast shadow (by column), and those of them
// with a cast neighbour, in one row.
struct UndecidedRow {
  std::vector<int> cols;
  std::vector<int> next_to_cast;
};

// The masks' rows a pixel's test reads.
struct CastRows {
  const std::uint8_t* shadow;
  const std::uint8_t* cast;
  bool at(int col) const { return shadow[col] != 0 && cast[col] != 0; }
};

bool cast_next_to(const std::vector<CastRows>& rows, int col, int width) {
  for (const CastRows& r : rows) {
    for (int c = std::max(col - 1, 0); c <= std::min(col + 1, width - 1); ++c) {
      if (r.at(c))
        return true;
    }
  }
  return false;
}

}  // namespace

// A shadow region holds cast shadow exactly when each of its other pixels'
// components (8-connected, within the region's non-cast pixels) touches a
// cast pixel: the region is connected, so a component that is not all of it
// borders another of its pixels, which is cast (else the component would
// reach further). So the cast pixels are shadow, and a fill from the
// non-cast pixels next to them over the non-cast shadow pixels finds the
// rest: no labelling of the whole image (a full-size int image per lamp).
RidgeStateMap::RidgeStateMap(const LampShadows& shadows) {
  const cv::Size size = shadows.shadow.size();
  state_.create(size, CV_8UC1);
  std::vector<UndecidedRow> undecided(static_cast<size_t>(size.height));
  cv::parallel_for_(cv::Range(0, size.height), [&](const cv::Range& range) {
    std::vector<CastRows> around;
    for (int row = range.start; row < range.end; ++row) {
      around.clear();
      for (int r = std::max(row - 1, 0); r <= std::min(row + 1, size.height - 1); ++r)
        around.push_back({shadows.shadow.ptr<std::uint8_t>(r), shadows.cast.ptr<std::uint8_t>(r)});
      const std::uint8_t* shadow = shadows.shadow.ptr<std::uint8_t>(row);
      const std::uint8_t* cast = shadows.cast.ptr<std::uint8_t>(row);
      const std::uint8_t* valid = shadows.valid.ptr<std::uint8_t>(row);
      std::uint8_t* out = state_.ptr<std::uint8_t>(row);
      UndecidedRow& found = undecided[static_cast<size_t>(row)];
      for (int col = 0; col < size.width; ++col) {
        if (!shadow[col]) {
          out[col] = code(valid[col] ? RidgeState::lit : RidgeState::unknown);
        } else if (cast[col]) {
          out[col] = code(RidgeState::shadow);
        } else {
          out[col] = kUndecided;
          found.cols.push_back(col);
          if (cast_next_to(around, col, size.width))
            found.next_to_cast.push_back(col);
        }
      }
    }
  });
  std::vector<cv::Point> stack;
  const auto reach = [&](int col, int row) {
    std::uint8_t& s = state_.at<std::uint8_t>(row, col);
    if (s != kUndecided)
      return;
    s = code(RidgeState::shadow);
    stack.emplace_back(col, row);
  };
  for (int row = 0; row < size.height; ++row) {
    for (const int col : undecided[static_cast<size_t>(row)].next_to_cast) {
      reach(col, row);
      while (!stack.empty()) {
        const cv::Point p = stack.back();
        stack.pop_back();
        for (int r = std::max(p.y - 1, 0); r <= std::min(p.y + 1, size.height - 1); ++r) {
          for (int c = std::max(p.x - 1, 0); c <= std::min(p.x + 1, size.width - 1); ++c)
            reach(c, r);
        }
      }
    }
  }
  // What the fill did not reach is an attached-only region: lit.
  for (int row = 0; row < size.height; ++row) {
    std::uint8_t* out = state_.ptr<std::uint8_t>(row);
    for (const int col : undecided[static_cast<size_t>(row)].cols) {
      if (out[col] == kUndecided)
        out[col] = code(RidgeState::lit);
    }
  }
}

}  // namespace horizon::pipeline::detail
