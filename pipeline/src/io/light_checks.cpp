#include "light_checks.hpp"

#include <cmath>
#include <sstream>

#include "horizon/pipeline/io/light_file.hpp"

namespace horizon::pipeline::io_detail {
namespace {

std::string vector_text(const cv::Vec3d& v) {
  std::ostringstream text;
  text << "(" << v[0] << ", " << v[1] << ", " << v[2] << ")";
  return text.str();
}

double degrees(double radians) {
  return radians * 180.0 / CV_PI;
}

}  // namespace

cv::Vec3d checked_direction(const cv::Vec3d& direction, const std::string& where) {
  const double length = cv::norm(direction);
  if (!(std::abs(length - 1.0) <= kUnitTolerance)) {
    std::ostringstream message;
    message << where << ": the direction " << vector_text(direction) << " has length " << length
            << "; a light direction must be a unit vector (length within " << kUnitTolerance
            << " of 1)";
    throw ImportError(message.str());
  }
  const cv::Vec3d unit = direction / length;
  if (!(unit[2] > 0.0)) {
    std::ostringstream message;
    message << where << ": the direction " << vector_text(direction)
            << " is not above the target plane (elevation " << degrees(std::asin(unit[2]))
            << " degrees; z must be > 0, toward the camera)";
    throw ImportError(message.str());
  }
  return unit;
}

cv::Vec3d checked_position(const cv::Vec3d& position_mm, const std::string& where) {
  if (!(position_mm[2] > 0.0))
    throw ImportError(where + ": the light at " + vector_text(position_mm) +
                      " mm is not above the target plane (z must be > 0)");
  return position_mm;
}

}  // namespace horizon::pipeline::io_detail
