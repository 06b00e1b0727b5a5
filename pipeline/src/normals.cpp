#include "horizon/pipeline/normals.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <limits>
#include <memory>
#include <stdexcept>

#include "lamp_rows.hpp"
#include "normals_batch.hpp"

namespace horizon::pipeline {
namespace {

using detail::kBatchPixels;
using detail::kMaxLamps;
using detail::PixelBatch;

// Lamps in a mask of eight bits. std::popcount is a library call on the
// x86-64 baseline (no POPCNT), made for every pixel here.
constexpr std::array<uchar, 256> kLampCounts = [] {
  std::array<uchar, 256> counts{};
  for (unsigned mask = 0; mask < 256; ++mask)
    counts[mask] = static_cast<uchar>(std::popcount(mask));
  return counts;
}();

int lamp_count(std::uint32_t mask) {
  return kLampCounts[mask & 0xffu];
}

NormalMaps allocate(cv::Size size) {
  return {cv::Mat(size, CV_32FC3), cv::Mat(size, CV_32FC1), cv::Mat(size, CV_8UC1),
          cv::Mat(size, CV_8UC1),  cv::Mat(size, CV_32FC1), cv::Mat(size, CV_8UC1)};
}

// A tile: up to kBatchPixels pixels of one row, with their fits, and the
// batch the pixels that dropped a lamp are gathered into for the next fit.
struct Tile {
  PixelBatch pixels;
  PixelBatch retry;
  int retry_from[kBatchPixels];  // the tile index of each retried pixel
  float x_mm[kBatchPixels], y_mm[kBatchPixels];
};

// Output row pointers, so storing a pixel is a handful of writes.
struct OutputRow {
  cv::Vec3f* normals;
  float* albedo;
  uchar* lamps_used;
  uchar* lamp_bits;
  float* residual;
  uchar* valid;

  OutputRow(NormalMaps& out, int row)
      : normals(out.normals.ptr<cv::Vec3f>(row)),
        albedo(out.albedo.ptr<float>(row)),
        lamps_used(out.lamps_used.ptr<uchar>(row)),
        lamp_bits(out.lamp_bits.ptr<uchar>(row)),
        residual(out.residual.ptr<float>(row)),
        valid(out.valid.ptr<uchar>(row)) {}

  // The tile's pixels from column col0 on.
  void store(int col0, const Tile& tile) const;
};

void check_inputs(const std::vector<CorrectedImage>& images, const std::vector<cv::Vec3d>& lamps) {
  if (images.size() != lamps.size() || images.size() < 3 || images.size() > kMaxLamps) {
    throw std::invalid_argument("photometric stereo needs 3 to 8 images, one per lamp position");
  }
  for (const auto& image : images) {
    if (image.value.size() != images.front().value.size()) {
      throw std::invalid_argument("corrected images differ in size");
    }
  }
}

void OutputRow::store(int col0, const Tile& tile) const {
  const PixelBatch& b = tile.pixels;
  for (int i = 0; i < b.size; ++i) {
    const int col = col0 + i;
    if (b.ok[i] == 0) {
      normals[col] = cv::Vec3f();
      albedo[col] = residual[col] = 0.0f;
      lamps_used[col] = lamp_bits[col] = valid[col] = 0;
      continue;
    }
    normals[col] = cv::Vec3f(b.nx[i], b.ny[i], b.nz[i]);
    albedo[col] = b.albedo[i];
    lamps_used[col] = kLampCounts[b.used[i] & 0xffu];
    lamp_bits[col] = static_cast<uchar>(b.used[i]);
    residual[col] = b.residual[i];
    valid[col] = 255;
  }
}

struct RowInputs {
  std::array<const float*, kMaxLamps> value{};
  std::array<const uchar*, kMaxLamps> valid{};
};

void load_tile(const detail::BatchKernels& kernels, const std::vector<cv::Vec3d>& lamps_mm,
               const cv::Matx33d& px_to_mm, const RowInputs& in, int row, int col0, int count,
               Tile& tile) {
  PixelBatch& b = tile.pixels;
  b.size = count;
  detail::row_world_positions(px_to_mm, row, col0, count, tile.x_mm, tile.y_mm);
  for (int i = 0; i < count; ++i)
    b.usable[i] = 0;
  for (size_t k = 0; k < lamps_mm.size(); ++k) {
    const detail::LampPosition lamp{static_cast<float>(lamps_mm[k][0]),
                                    static_cast<float>(lamps_mm[k][1]),
                                    static_cast<float>(lamps_mm[k][2])};
    kernels.lamp_directions(b, static_cast<int>(k), lamp, tile.x_mm, tile.y_mm);
    const float* value = in.value[k] + col0;
    const uchar* valid = in.valid[k] + col0;
    for (int i = 0; i < count; ++i) {
      b.value[k][i] = value[i];
      b.usable[i] |= valid[i] != 0 ? 1u << k : 0u;
    }
  }
}

// After a fit of `batch` (tile indices in `from`, or the tile itself when
// null): a pixel with no contradicting lamp is done, one with a lamp to drop
// goes to the retry list if enough lamps remain; the others get no normal.
// Returns the retry list's length.
int settle(Tile& tile, const PixelBatch& batch, const int* from, int min_lamps, int* retry) {
  PixelBatch& t = tile.pixels;
  int retries = 0;
  for (int j = 0; j < batch.size; ++j) {
    const int i = from ? from[j] : j;
    const bool fitted = lamp_count(batch.used[j]) >= min_lamps && batch.ok[j] != 0;
    t.ok[i] = fitted && batch.worst[j] < 0 ? 1 : 0;
    if (!fitted)
      continue;
    if (batch.worst[j] < 0) {
      t.gx[i] = batch.gx[j];
      t.gy[i] = batch.gy[j];
      t.gz[i] = batch.gz[j];
      continue;
    }
    t.used[i] = batch.used[j] & ~(1u << batch.worst[j]);
    if (lamp_count(t.used[i]) >= min_lamps)
      retry[retries++] = i;
  }
  return retries;
}

void gather_retries(Tile& tile, int count) {
  const PixelBatch& t = tile.pixels;
  PixelBatch& r = tile.retry;
  r.size = count;
  for (int k = 0; k < kMaxLamps; ++k) {
    for (int j = 0; j < count; ++j) {
      const int i = tile.retry_from[j];
      r.lx[k][j] = t.lx[k][i];
      r.ly[k][j] = t.ly[k][i];
      r.lz[k][j] = t.lz[k][i];
      r.value[k][j] = t.value[k][i];
    }
  }
  for (int j = 0; j < count; ++j)
    r.used[j] = t.used[tile.retry_from[j]];
}

// Fit, drop the lamp that most contradicts the fit, fit again (the
// selection of docs/pipeline.md, stage 3): every pixel's first fit at once,
// then the pixels that dropped a lamp, gathered, until none is left.
void fit_tile(const detail::BatchKernels& kernels, Tile& tile, const detail::FitLimits& limits,
              int min_lamps) {
  kernels.select_initial_lamps(tile.pixels, limits);
  kernels.fit_used_lamps(tile.pixels);
  kernels.find_worst_lamps(tile.pixels, limits);
  int retries = settle(tile, tile.pixels, nullptr, min_lamps, tile.retry_from);
  while (retries > 0) {
    gather_retries(tile, retries);
    kernels.fit_used_lamps(tile.retry);
    kernels.find_worst_lamps(tile.retry, limits);
    // The next list overwrites the one being read: entry j is read before
    // any entry past j - 1 is written.
    retries = settle(tile, tile.retry, tile.retry_from, min_lamps, tile.retry_from);
  }
  kernels.finish_fits(tile.pixels);
}

}  // namespace

NormalMaps estimate_normals(const std::vector<CorrectedImage>& images,
                            const std::vector<cv::Vec3d>& lamps_mm, const cv::Matx33d& px_to_mm,
                            const NormalParams& params) {
  check_inputs(images, lamps_mm);
  const cv::Size size = images.front().value.size();
  NormalMaps out = allocate(size);
  const float highlight_ratio = params.drop_highlights ? static_cast<float>(params.highlight_ratio)
                                                       : std::numeric_limits<float>::infinity();
  const detail::FitLimits limits{static_cast<float>(params.shadow_fraction),
                                 static_cast<float>(params.shadow_ratio),
                                 static_cast<float>(params.min_cosine), highlight_ratio,
                                 static_cast<float>(params.min_glint_excess)};
  const detail::BatchKernels& kernels = detail::batch_kernels();
  cv::parallel_for_(cv::Range(0, size.height), [&](const cv::Range& rows) {
    // Value-initialised: the lamps beyond the session's count stay zero.
    const auto tile = std::make_unique<Tile>();
    RowInputs in;
    for (int row = rows.start; row < rows.end; ++row) {
      for (size_t k = 0; k < images.size(); ++k) {
        in.value[k] = images[k].value.ptr<float>(row);
        in.valid[k] = images[k].valid.ptr<uchar>(row);
      }
      const OutputRow out_row(out, row);
      for (int col = 0; col < size.width; col += kBatchPixels) {
        load_tile(kernels, lamps_mm, px_to_mm, in, row, col,
                  std::min(kBatchPixels, size.width - col), *tile);
        fit_tile(kernels, *tile, limits, params.min_lamps);
        out_row.store(col, *tile);
      }
    }
  });
  return out;
}

}  // namespace horizon::pipeline
