#pragma once

// 8-connected regions of a mask in one linear pass. Filling region by region
// (cv::floodFill) clears a full-size mask per call inside OpenCV, which makes
// a surface with thousands of small shadows (plaster, fabric) quadratic.

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

namespace horizon::pipeline::detail {

// The labels' memory (a full-size int image) comes from a small pool and goes
// back to it when the Regions is destroyed: fresh memory of that size comes
// from the kernel page by page (a fault per 4 KB), and each lamp labels two
// such images. A labels matrix still shared elsewhere is not pooled.
struct Regions {
  Regions() = default;
  Regions(const Regions&) = delete;
  Regions& operator=(const Regions&) = delete;
  Regions(Regions&&) noexcept = default;
  Regions& operator=(Regions&&) noexcept = default;
  ~Regions();

  cv::Mat labels;         // CV_32SC1, 0 where the mask is 0, else 1..count
  std::vector<int> area;  // pixels per label (area[0]: the background's), or 0s
};

// The 8-connected components of the non-zero pixels of `mask` (CV_8UC1);
// without `with_areas` the areas are left empty (a third faster).
Regions label_regions(const cv::Mat& mask, bool with_areas = true);

// out(p) = value_of_label[labels(p)] for every pixel; `out` is CV_8UC1.
void paint_regions(const Regions& regions, const std::vector<std::uint8_t>& value_of_label,
                   cv::Mat& out);

// `kept` (CV_8UC1) = 255 where the pixel of `candidates` (CV_8UC1, non-zero)
// is in an 8-connected region of at least `min_area` pixels, else 0: what
// label_regions and paint_regions give by area. For the small areas of noise
// specks no labelling is needed: a pixel with min_area - 1 candidate
// neighbours is in a region that large, and each of the few others is
// settled by a fill that stops at min_area pixels.
void keep_large_regions(const cv::Mat& candidates, int min_area, cv::Mat& kept);

}  // namespace horizon::pipeline::detail
