#include "horizon_sweep.hpp"

#include <cmath>
#include <vector>

namespace horizon::sim::detail {

namespace {

struct Sample {
  double s;  // position along the direction
  double h;
};

double slope(const Sample& from, const Sample& to) {
  return (to.h - from.h) / (to.s - from.s);
}

// The tangent from a new sample (behind all others) to the hull of those ahead;
// hull points it passes over can never be a later sample's tangent either.
double tangent(std::vector<Sample>& hull, const Sample& here) {
  while (hull.size() >= 2 &&
         slope(here, hull[hull.size() - 1]) <= slope(here, hull[hull.size() - 2])) {
    hull.pop_back();
  }
  return hull.empty() ? 0.0 : std::max(0.0, slope(here, hull.back()));
}

void sweep_line(const cv::Mat& height, cv::Mat& out, cv::Point start, int dc, int dr, double step,
                std::vector<Sample>& hull) {
  hull.clear();
  const cv::Rect grid(0, 0, height.cols, height.rows);
  double s = 0.0;
  for (cv::Point p = start; grid.contains(p); p -= cv::Point(dc, dr), s -= step) {
    const Sample here{s, height.at<float>(p)};
    out.at<float>(p) = static_cast<float>(tangent(hull, here));
    hull.push_back(here);
  }
}

// The first cell of every line: the cells whose next cell ahead is off the grid.
std::vector<cv::Point> line_starts(cv::Size size, int dc, int dr) {
  const cv::Rect grid(0, 0, size.width, size.height);
  std::vector<cv::Point> starts;
  for (int r = 0; r < size.height; ++r) {
    for (int c = 0; c < size.width; ++c) {
      if (!grid.contains(cv::Point(c + dc, r + dr))) {
        starts.emplace_back(c, r);
      }
    }
  }
  return starts;
}

}  // namespace

cv::Mat horizon_tan_grid(const cv::Mat& height_mm, double cell_mm, int dc, int dr) {
  CV_Assert(height_mm.type() == CV_32FC1);
  cv::Mat out(height_mm.size(), CV_32FC1);
  const std::vector<cv::Point> starts = line_starts(height_mm.size(), dc, dr);
  const double step = cell_mm * std::hypot(dc, dr);
  cv::parallel_for_(cv::Range(0, static_cast<int>(starts.size())), [&](const cv::Range& range) {
    std::vector<Sample> hull;
    for (int i = range.start; i < range.end; ++i) {
      sweep_line(height_mm, out, starts[static_cast<std::size_t>(i)], dc, dr, step, hull);
    }
  });
  return out;
}

}  // namespace horizon::sim::detail
