#pragma once

// V4L2 pixel formats the camera can turn into a Frame: CV_16UC1 grey where
// 65535 is the format's full scale, the camera response left as it is (the
// session records it and the pipeline linearises).

#include <cstddef>
#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace horizon::drivers::v4l2 {

// "YUYV", "Y16" or "Y16 " -> the V4L2 code; nullopt when it is not 1-4 characters.
std::optional<std::uint32_t> fourcc_from_string(const std::string& text);
std::string fourcc_to_string(std::uint32_t fourcc);  // "Y16 " keeps its space

bool is_convertible(std::uint32_t fourcc);  // YUYV, GREY, Y10, Y12, Y16, MJPG, JPEG
bool is_compressed(std::uint32_t fourcc);   // MJPG, JPEG

// Of the formats a device offers, the one to use when the config names none:
// the deepest uncompressed grey, then YUYV, then MJPEG only when nothing else.
std::optional<std::uint32_t> preferred_format(const std::vector<std::uint32_t>& offered);

struct ImageLayout {
  std::uint32_t fourcc = 0;
  int width = 0;
  int height = 0;
  std::size_t bytes_per_line = 0;  // may exceed width * bytes per pixel (padding)
};

// Bytes per pixel of an uncompressed format (0 for compressed ones).
std::size_t bytes_per_pixel(std::uint32_t fourcc);

struct GreyImage {
  cv::Mat image;             // CV_16UC1
  int saturated_pixels = 0;  // pixels at the format's maximum code
};

// Why a buffer could not be converted (short data, a JPEG that does not decode).
class ConversionError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Converts one captured buffer; throws ConversionError.
GreyImage convert_to_grey16(std::span<const std::uint8_t> data, const ImageLayout& layout);

}  // namespace horizon::drivers::v4l2
