#include "horizon/drivers/libcamera/frame_conversion.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "horizon/drivers/hardware_fault.hpp"

namespace horizon::drivers {

namespace {

constexpr std::array kLumaFirstFormats{"YUV420", "YVU420", "NV12", "NV21"};

// Unpacked mono raw: little-endian 16-bit words, the value in the low bits.
int unpacked_bits(const std::string& format) {
  if (format == "R10") {
    return 10;
  }
  if (format == "R12") {
    return 12;
  }
  if (format == "R16") {
    return 16;
  }
  return 0;
}

int packed_bits(const std::string& format) {
  if (format == "R10_CSI2P") {
    return 10;
  }
  if (format == "R12_CSI2P") {
    return 12;
  }
  return 0;
}

bool is_luma_first(const std::string& format) {
  return std::find(kLumaFirstFormats.begin(), kLumaFirstFormats.end(), format) !=
         kLumaFirstFormats.end();
}

// Scales a code of `bits` bits to 0..65535, rounding, so full scale maps to 65535.
std::uint16_t scale_code(unsigned code, int bits) {
  const double max_code = std::ldexp(1.0, bits) - 1.0;
  const double clamped = std::min(static_cast<double>(code), max_code);
  return static_cast<std::uint16_t>(std::lround(clamped * 65535.0 / max_code));
}

std::size_t min_row_bytes(const std::string& format, int width) {
  const auto w = static_cast<std::size_t>(width);
  if (unpacked_bits(format) != 0) {
    return 2 * w;
  }
  if (packed_bits(format) == 10) {
    return (w + 3) / 4 * 5;
  }
  if (packed_bits(format) == 12) {
    return (w + 1) / 2 * 3;
  }
  return w;
}

void check_plane(std::span<const std::uint8_t> plane, const AppliedStream& stream,
                 const std::string& camera) {
  const std::size_t row = min_row_bytes(stream.pixel_format, stream.width);
  const auto stride = static_cast<std::size_t>(stream.stride);
  const auto height = static_cast<std::size_t>(stream.height);
  if (stream.width <= 0 || height == 0 || stride < row) {
    throw HardwareFault(FaultCode::IoError, "libcamera camera '" + camera +
                                                "' reported an impossible stream layout (" +
                                                stream.pixel_format + ", stride " +
                                                std::to_string(stream.stride) + ")");
  }
  const std::size_t needed = stride * (height - 1) + row;
  if (plane.size() < needed) {
    throw HardwareFault(FaultCode::IoError,
                        "libcamera camera '" + camera + "' delivered a short buffer (" +
                            std::to_string(plane.size()) + " bytes, " + std::to_string(needed) +
                            " needed); the frame is incomplete");
  }
}

// 8-bit luma or R8. Limited-range luma (16-235) is stretched to full scale.
void convert_bytes(std::span<const std::uint8_t> plane, const AppliedStream& stream, cv::Mat& out) {
  const bool limited = is_luma_first(stream.pixel_format) && !stream.full_range;
  std::array<std::uint16_t, 256> lut{};
  for (unsigned v = 0; v < 256; ++v) {
    if (limited) {
      const double level = (std::clamp(v, 16U, 235U) - 16.0) / 219.0;
      lut[v] = static_cast<std::uint16_t>(std::lround(level * 65535.0));
    } else {
      lut[v] = static_cast<std::uint16_t>(v * 257U);
    }
  }
  for (int y = 0; y < stream.height; ++y) {
    const std::uint8_t* src = plane.data() + static_cast<std::size_t>(y) * stream.stride;
    auto* dst = out.ptr<std::uint16_t>(y);
    for (int x = 0; x < stream.width; ++x) {
      dst[x] = lut[src[x]];
    }
  }
}

// Codes of `bits` bits to 0..65535, as a table: a 12 MP frame is too many
// pixels to round each one in floating point.
std::vector<std::uint16_t> scale_table(int bits) {
  std::vector<std::uint16_t> table(std::size_t{1} << bits);
  for (std::size_t code = 0; code < table.size(); ++code) {
    table[code] = scale_code(static_cast<unsigned>(code), bits);
  }
  return table;
}

void convert_words(std::span<const std::uint8_t> plane, const AppliedStream& stream, int bits,
                   cv::Mat& out) {
  const std::vector<std::uint16_t> table = scale_table(bits);
  const unsigned mask = (1U << bits) - 1U;  // bits above the depth are not the pixel's
  for (int y = 0; y < stream.height; ++y) {
    const std::uint8_t* src = plane.data() + static_cast<std::size_t>(y) * stream.stride;
    auto* dst = out.ptr<std::uint16_t>(y);
    for (int x = 0; x < stream.width; ++x) {
      const unsigned code = src[2 * x] | (static_cast<unsigned>(src[2 * x + 1]) << 8U);
      dst[x] = table[code & mask];
    }
  }
}

// MIPI CSI-2 packing: RAW10 puts the 8 high bits of 4 pixels in 4 bytes and
// their 2 low bits in a fifth; RAW12 puts 2 pixels' high bytes then a byte of
// their low nibbles.
unsigned packed_code(const std::uint8_t* row, int x, int bits) {
  if (bits == 10) {
    const std::uint8_t* group = row + static_cast<std::size_t>(x / 4) * 5;
    const int i = x % 4;
    return (static_cast<unsigned>(group[i]) << 2U) | ((group[4] >> (2 * i)) & 0x3U);
  }
  const std::uint8_t* group = row + static_cast<std::size_t>(x / 2) * 3;
  const int i = x % 2;
  return (static_cast<unsigned>(group[i]) << 4U) | ((group[2] >> (4 * i)) & 0xFU);
}

void convert_packed(std::span<const std::uint8_t> plane, const AppliedStream& stream, int bits,
                    cv::Mat& out) {
  const std::vector<std::uint16_t> table = scale_table(bits);
  for (int y = 0; y < stream.height; ++y) {
    const std::uint8_t* src = plane.data() + static_cast<std::size_t>(y) * stream.stride;
    auto* dst = out.ptr<std::uint16_t>(y);
    for (int x = 0; x < stream.width; ++x) {
      dst[x] = table[packed_code(src, x, bits)];
    }
  }
}

}  // namespace

bool is_mono_raw_format(const std::string& pixel_format) {
  return pixel_format == "R8" || unpacked_bits(pixel_format) != 0 || packed_bits(pixel_format) != 0;
}

bool is_supported_grey_format(const std::string& pixel_format) {
  return is_mono_raw_format(pixel_format) || is_luma_first(pixel_format);
}

cv::Mat convert_to_grey16(std::span<const std::uint8_t> plane, const AppliedStream& stream,
                          const std::string& camera) {
  if (!is_supported_grey_format(stream.pixel_format)) {
    throw HardwareFault(FaultCode::Unsupported, "libcamera camera '" + camera + "' delivers " +
                                                    stream.pixel_format +
                                                    ", which this backend cannot read as grey");
  }
  check_plane(plane, stream, camera);
  cv::Mat out(stream.height, stream.width, CV_16UC1);
  if (const int bits = unpacked_bits(stream.pixel_format); bits != 0) {
    convert_words(plane, stream, bits, out);
  } else if (const int packed = packed_bits(stream.pixel_format); packed != 0) {
    convert_packed(plane, stream, packed, out);
  } else {
    convert_bytes(plane, stream, out);
  }
  return out;
}

int count_saturated(const cv::Mat& grey16) {
  return cv::countNonZero(grey16 == 65535);
}

}  // namespace horizon::drivers
