#include "normals_batch.hpp"

#include <cstdint>

namespace horizon::pipeline::detail {

namespace baseline_kernels {
#include "normals_batch_kernels.hpp"
}  // namespace baseline_kernels

namespace {

BatchKernels baseline_table() {
  using namespace baseline_kernels;
  return {lamp_directions, select_initial_lamps, fit_used_lamps, find_worst_lamps, finish_fits};
}

}  // namespace

const BatchKernels& baseline_batch_kernels() {
  static const BatchKernels table = baseline_table();
  return table;
}

#ifndef HORIZON_AVX2_KERNELS
const BatchKernels* avx2_batch_kernels() {
  return nullptr;
}
#endif

// The AVX2 set when this build has it (x86-64) and the CPU runs it: the same
// results, about a quarter less time for the normals on the development
// machine (docs/performance.md).
const BatchKernels& batch_kernels() {
  static const BatchKernels& chosen = [&]() -> const BatchKernels& {
    const BatchKernels* avx2 = avx2_batch_kernels();
    return avx2 ? *avx2 : baseline_batch_kernels();
  }();
  return chosen;
}

}  // namespace horizon::pipeline::detail
