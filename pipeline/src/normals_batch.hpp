#pragma once

// The per-pixel photometric-stereo fit of normals.cpp, done for a batch of
// pixels at once: every step is a loop over the batch's pixels with the
// eight lamps unrolled inside, so GCC vectorises across pixels (built with
// -O3 -fno-math-errno -ffp-contract=off, pipeline/CMakeLists.txt). Each pixel
// gets exactly the operations, in the same order, that a one-pixel-at-a-time
// fit would do; branches became selects.

#include <cstdint>

namespace horizon::pipeline::detail {

constexpr int kMaxLamps = 8;
constexpr int kBatchPixels = 128;

// Structure of arrays, lamp-major. Lamps beyond the session's count are zero
// and never usable, so every loop runs over all eight (a weight of 0 adds
// exact zeros to the sums).
struct PixelBatch {
  int size = 0;                       // pixels in the batch
  float lx[kMaxLamps][kBatchPixels];  // unit direction to each lamp
  float ly[kMaxLamps][kBatchPixels];
  float lz[kMaxLamps][kBatchPixels];
  float value[kMaxLamps][kBatchPixels];  // corrected value under each lamp
  std::uint32_t usable[kBatchPixels];    // bit k: lamp k trusted (reference fine, nothing clipped)
  std::uint32_t used[kBatchPixels];      // bit k: lamp k in the fit
  // The fit of `used`: g = albedo * normal, the inverse of the normal
  // equations' matrix (xx, xy, xz, yy, yz, zz) for the leverages, whether it
  // is usable (matrix invertible, normal toward the camera), and the lamp
  // that most contradicts it (-1: none).
  float gx[kBatchPixels], gy[kBatchPixels], gz[kBatchPixels];
  float inverse[6][kBatchPixels];
  std::int32_t ok[kBatchPixels];
  std::int32_t worst[kBatchPixels];
  // What the outputs need of a finished fit: unit normal, albedo and the RMS
  // residual relative to the albedo (meaningless where the fit is not ok).
  // In the same struct as the inputs, so GCC sees the loops' loads and
  // stores cannot overlap and needs no run-time alias checks.
  float nx[kBatchPixels], ny[kBatchPixels], nz[kBatchPixels];
  float albedo[kBatchPixels], residual[kBatchPixels];
};

struct FitLimits {
  float shadow_fraction;  // NormalParams, as floats
  float shadow_ratio;
  float min_cosine;
  float highlight_ratio;  // +inf: highlights are not dropped
  float min_glint_excess;
};

struct LampPosition {
  float x, y, z;  // mm, world frame
};

// The kernels, one set per instruction set (normals_batch_kernels.hpp).
struct BatchKernels {
  // lx, ly, lz of lamp k: the unit direction from each pixel's world
  // position (x_mm, y_mm) on the target plane to the lamp.
  void (*lamp_directions)(PixelBatch& batch, int k, const LampPosition& lamp, const float* x_mm,
                          const float* y_mm);
  // used = the usable lamps brighter than shadow_fraction of the brightest.
  void (*select_initial_lamps)(PixelBatch& batch, const FitLimits& limits);
  // Least squares of l_k . g = I_k over the used lamps, by the 3x3 normal
  // equations and their inverse by cofactors.
  void (*fit_used_lamps)(PixelBatch& batch);
  // The used lamp that most contradicts the fit: the first seen at a grazing
  // angle, else, relative to its leave-one-out prediction (from the fit's
  // leverage), the darkest below shadow_ratio, unless a glint (above
  // highlight_ratio by min_glint_excess) is farther off in units of light.
  void (*find_worst_lamps)(PixelBatch& batch, const FitLimits& limits);
  // The outputs of each pixel's fit (g, used) into nx ... residual.
  void (*finish_fits)(PixelBatch& batch);
};

// The fastest set this CPU runs; every set gives the same results.
const BatchKernels& batch_kernels();
const BatchKernels& baseline_batch_kernels();
// The AVX2 set, or null when the build or the CPU has none.
const BatchKernels* avx2_batch_kernels();

}  // namespace horizon::pipeline::detail
