#include "regions.hpp"

#include <algorithm>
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

// Above this area the fills cost more than labelling the whole image.
constexpr int kLocalAreaLimit = 9;

// Candidate pixels among the 8 neighbours of (col, row).
int candidate_neighbours(const cv::Mat& candidates, int col, int row) {
  int count = 0;
  for (int r = std::max(row - 1, 0); r <= std::min(row + 1, candidates.rows - 1); ++r) {
    const std::uint8_t* c = candidates.ptr<std::uint8_t>(r);
    for (int k = std::max(col - 1, 0); k <= std::min(col + 1, candidates.cols - 1); ++k)
      count += c[k] != 0 ? 1 : 0;
  }
  return count - 1;  // not the pixel itself
}

// Whether the 8-connected region of `start` holds at least `min_area`
// pixels, by a fill that stops there (`seen`: scratch).
bool region_reaches(const cv::Mat& candidates, cv::Point start, int min_area,
                    std::vector<cv::Point>& seen) {
  const cv::Rect image({0, 0}, candidates.size());
  seen.assign(1, start);
  for (size_t i = 0; i < seen.size(); ++i) {
    for (int dr = -1; dr <= 1; ++dr) {
      for (int dc = -1; dc <= 1; ++dc) {
        const cv::Point q = seen[i] + cv::Point(dc, dr);
        if (!image.contains(q) || !candidates.at<std::uint8_t>(q) ||
            std::find(seen.begin(), seen.end(), q) != seen.end())
          continue;
        seen.push_back(q);
        if (static_cast<int>(seen.size()) >= min_area)
          return true;
      }
    }
  }
  return static_cast<int>(seen.size()) >= min_area;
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

void keep_large_regions(const cv::Mat& candidates, int min_area, cv::Mat& kept) {
  constexpr std::uint8_t kKept = 255;
  if (min_area > kLocalAreaLimit) {
    const Regions regions = label_regions(candidates);
    std::vector<std::uint8_t> value(regions.area.size(), 0);
    for (std::size_t label = 1; label < value.size(); ++label)
      value[label] = regions.area[label] >= min_area ? kKept : 0;
    paint_regions(regions, value, kept);
    return;
  }
  kept.create(candidates.size(), CV_8UC1);
  std::vector<std::vector<int>> unsettled(static_cast<std::size_t>(candidates.rows));
  cv::parallel_for_(cv::Range(0, candidates.rows), [&](const cv::Range& rows) {
    for (int row = rows.start; row < rows.end; ++row) {
      const std::uint8_t* c = candidates.ptr<std::uint8_t>(row);
      std::uint8_t* out = kept.ptr<std::uint8_t>(row);
      for (int col = 0; col < candidates.cols; ++col) {
        out[col] = 0;
        if (!c[col])
          continue;
        if (candidate_neighbours(candidates, col, row) + 1 >= min_area)
          out[col] = kKept;
        else
          unsettled[static_cast<std::size_t>(row)].push_back(col);
      }
    }
  });
  std::vector<cv::Point> seen;
  for (int row = 0; row < candidates.rows; ++row) {
    for (const int col : unsettled[static_cast<std::size_t>(row)]) {
      if (region_reaches(candidates, {col, row}, min_area, seen))
        kept.at<std::uint8_t>(row, col) = kKept;
    }
  }
}

}  // namespace horizon::pipeline::detail
