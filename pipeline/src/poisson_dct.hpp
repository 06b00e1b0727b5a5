#pragma once

// The Neumann Poisson equation on a grid, solved by the discrete cosine
// transform: the normal-integration baseline's solve, and the preconditioner
// of the height field's conjugate gradients.

#include <opencv2/core.hpp>

namespace horizon::pipeline::detail {

// The next size cv::dct takes (even) that is also fast.
int even_fast_size(int n);

// Solves (laplacian - screen) h = rhs with Neumann boundaries, in place:
// `rhs` (CV_32FC1, even sizes) becomes h. The 5-point Laplacian has unit
// edge weights; with `screen` 0 the constant term is dropped (mean 0).
void solve_poisson_neumann(cv::Mat& rhs, double screen);

}  // namespace horizon::pipeline::detail
