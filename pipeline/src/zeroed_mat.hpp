#pragma once

// Full-size images that start at zero and are written only in a few places
// (the ridges' heights and points, the horizon maps away from ridges) cost a
// memset and a page fault per page with cv::Mat::zeros. From calloc, large
// blocks come as fresh pages the kernel has already zeroed (glibc skips the
// memset for them), and pages nobody writes are never faulted in: reading
// them maps the kernel's shared zero page.

#include <opencv2/core.hpp>

namespace horizon::pipeline::detail {

// A 2-D matrix of `type` with every element zero. It behaves as any cv::Mat
// (copies share it, clone() copies into ordinary memory).
cv::Mat zeroed_mat(cv::Size size, int type);

}  // namespace horizon::pipeline::detail
