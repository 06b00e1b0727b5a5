// The batch kernels compiled for AVX2 (pipeline/CMakeLists.txt builds this
// file with -mavx2 on x86-64 only; elsewhere avx2_batch_kernels is the stub in
// normals_batch.cpp). Only the kernels are in this file: nothing else may be
// compiled with AVX2 (see normals_batch_kernels.hpp).

#include <cstdint>

#include "normals_batch.hpp"

namespace horizon::pipeline::detail {

namespace avx2_kernels {
#include "normals_batch_kernels.hpp"
}  // namespace avx2_kernels

const BatchKernels* avx2_batch_kernels() {
  __builtin_cpu_init();  // harmless after the constructors, needed before them
  if (!__builtin_cpu_supports("avx2"))
    return nullptr;
  using namespace avx2_kernels;
  static const BatchKernels table{lamp_directions, select_initial_lamps, fit_used_lamps,
                                  find_worst_lamps, finish_fits};
  return &table;
}

}  // namespace horizon::pipeline::detail
