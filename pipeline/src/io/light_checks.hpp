#pragma once

// Checks every light of a light file passes, whatever its format.

#include <opencv2/core.hpp>
#include <string>

namespace horizon::pipeline::io_detail {

// A direction within kUnitTolerance of unit length and above the target
// plane (z > 0), normalised; ImportError naming `where` otherwise.
cv::Vec3d checked_direction(const cv::Vec3d& direction, const std::string& where);

// A position above the target plane (z > 0); ImportError otherwise.
cv::Vec3d checked_position(const cv::Vec3d& position_mm, const std::string& where);

}  // namespace horizon::pipeline::io_detail
