#pragma once

// 8-connected regions of a mask in one linear pass. Filling region by region
// (cv::floodFill) clears a full-size mask per call inside OpenCV, which makes
// a surface with thousands of small shadows (plaster, fabric) quadratic.

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

namespace horizon::pipeline::detail {

struct Regions {
  cv::Mat labels;         // CV_32SC1, 0 where the mask is 0, else 1..count
  std::vector<int> area;  // pixels per label (area[0]: the background's), or 0s
};

// The 8-connected components of the non-zero pixels of `mask` (CV_8UC1);
// without `with_areas` the areas are left empty (a third faster).
Regions label_regions(const cv::Mat& mask, bool with_areas = true);

// out(p) = value_of_label[labels(p)] for every pixel; `out` is CV_8UC1.
void paint_regions(const Regions& regions, const std::vector<std::uint8_t>& value_of_label,
                   cv::Mat& out);

}  // namespace horizon::pipeline::detail
