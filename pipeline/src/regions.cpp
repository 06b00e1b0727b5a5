#include "regions.hpp"

#include <mutex>
#include <opencv2/imgproc.hpp>
#include <utility>

namespace horizon::pipeline::detail {
namespace {

// Label buffers kept for the next labelling: as many as labellings run at
// once (one lamp per core), at most.
constexpr std::size_t kPooledBuffers = 2;

std::mutex& pool_mutex() {
  static std::mutex mutex;
  return mutex;
}

std::vector<cv::Mat>& pool() {
  static auto* buffers = new std::vector<cv::Mat>;  // never destroyed
  return *buffers;
}

// A pooled CV_32SC1 buffer of `size` if there is one, else an empty matrix
// (connectedComponents allocates it).
cv::Mat take_buffer(cv::Size size) {
  const std::lock_guard<std::mutex> lock(pool_mutex());
  std::vector<cv::Mat>& buffers = pool();
  for (auto it = buffers.begin(); it != buffers.end(); ++it) {
    if (it->size() == size) {
      cv::Mat buffer = std::move(*it);
      buffers.erase(it);
      return buffer;
    }
  }
  return {};
}

}  // namespace

Regions::~Regions() {
  // Only a buffer nobody else holds, continuous and of the labels' type.
  if (labels.empty() || labels.type() != CV_32SC1 || !labels.isContinuous() ||
      labels.u == nullptr || labels.u->refcount != 1)
    return;
  const std::lock_guard<std::mutex> lock(pool_mutex());
  std::vector<cv::Mat>& buffers = pool();
  if (buffers.size() >= kPooledBuffers)
    buffers.erase(buffers.begin());  // the oldest (perhaps of another size)
  buffers.push_back(std::move(labels));
}

Regions label_regions(const cv::Mat& mask, bool with_areas) {
  constexpr int kEightConnected = 8;
  Regions out;
  out.labels = take_buffer(mask.size());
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
