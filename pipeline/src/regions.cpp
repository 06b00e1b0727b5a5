#include "regions.hpp"

#include <opencv2/imgproc.hpp>

namespace horizon::pipeline::detail {

Regions label_regions(const cv::Mat& mask, bool with_areas) {
  constexpr int kEightConnected = 8;
  Regions out;
  if (!with_areas) {
    const int count = cv::connectedComponents(mask, out.labels, kEightConnected, CV_32S);
    out.area.assign(static_cast<std::size_t>(count), 0);
    return out;
  }
  cv::Mat stats;
  cv::Mat centroids;
  const int count =
      cv::connectedComponentsWithStats(mask, out.labels, stats, centroids, kEightConnected, CV_32S);
  out.area.resize(static_cast<std::size_t>(count));
  for (int label = 0; label < count; ++label) {
    out.area[static_cast<std::size_t>(label)] = stats.at<int>(label, cv::CC_STAT_AREA);
  }
  return out;
}

void paint_regions(const Regions& regions, const std::vector<std::uint8_t>& value_of_label,
                   cv::Mat& out) {
  out.create(regions.labels.size(), CV_8UC1);
  cv::parallel_for_(cv::Range(0, out.rows), [&](const cv::Range& rows) {
    for (int row = rows.start; row < rows.end; ++row) {
      const int* label = regions.labels.ptr<int>(row);
      std::uint8_t* o = out.ptr<std::uint8_t>(row);
      for (int col = 0; col < out.cols; ++col) {
        o[col] = value_of_label[static_cast<std::size_t>(label[col])];
      }
    }
  });
}

}  // namespace horizon::pipeline::detail
