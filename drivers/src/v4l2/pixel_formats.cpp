#include "horizon/drivers/v4l2/pixel_formats.hpp"

#include <linux/videodev2.h>

#include <algorithm>
#include <array>
#include <opencv2/imgcodecs.hpp>

namespace horizon::drivers::v4l2 {

namespace {

constexpr std::uint16_t kEightBitToSixteen = 257;  // 255 * 257 = 65535

std::uint16_t little_endian_16(const std::uint8_t* bytes) {
  return static_cast<std::uint16_t>(bytes[0] | (bytes[1] << 8));
}

// Bit replication maps a b-bit code onto 16 bits with 0 -> 0 and full scale -> 65535.
std::uint16_t widen_10(std::uint16_t code) {
  const unsigned v = code & 0x3FFU;
  return static_cast<std::uint16_t>((v << 6) | (v >> 4));
}
std::uint16_t widen_12(std::uint16_t code) {
  const unsigned v = code & 0xFFFU;
  return static_cast<std::uint16_t>((v << 4) | (v >> 8));
}

void check_uncompressed_size(std::span<const std::uint8_t> data, const ImageLayout& layout) {
  const std::size_t row_bytes =
      static_cast<std::size_t>(layout.width) * bytes_per_pixel(layout.fourcc);
  if (layout.width <= 0 || layout.height <= 0 || layout.bytes_per_line < row_bytes) {
    throw ConversionError("the driver reported an impossible layout (" +
                          std::to_string(layout.width) + "x" + std::to_string(layout.height) +
                          ", " + std::to_string(layout.bytes_per_line) + " bytes per line)");
  }
  const std::size_t needed = layout.bytes_per_line * (layout.height - 1) + row_bytes;
  if (data.size() < needed) {
    throw ConversionError("the frame is incomplete (" + std::to_string(data.size()) + " of " +
                          std::to_string(needed) + " bytes)");
  }
}

// Runs `code_at(row pointer, x)` for each pixel; codes equal to `max_code` count as saturated.
template <typename CodeAt, typename Widen>
GreyImage convert_rows(std::span<const std::uint8_t> data, const ImageLayout& layout,
                       unsigned max_code, CodeAt code_at, Widen widen) {
  check_uncompressed_size(data, layout);
  GreyImage out;
  out.image.create(layout.height, layout.width, CV_16UC1);
  for (int y = 0; y < layout.height; ++y) {
    const std::uint8_t* row = data.data() + layout.bytes_per_line * y;
    auto* dst = out.image.ptr<std::uint16_t>(y);
    for (int x = 0; x < layout.width; ++x) {
      const unsigned code = code_at(row, x);
      out.saturated_pixels += code >= max_code ? 1 : 0;
      dst[x] = widen(code);
    }
  }
  return out;
}

std::uint16_t times_257(unsigned code) {
  return static_cast<std::uint16_t>(code * kEightBitToSixteen);
}

GreyImage convert_jpeg(std::span<const std::uint8_t> data, const ImageLayout& layout) {
  // cv::Mat cannot point at const data; imdecode only reads it.
  const cv::Mat encoded(1, static_cast<int>(data.size()), CV_8UC1,
                        const_cast<std::uint8_t*>(data.data()));
  cv::Mat decoded;
  try {
    decoded = cv::imdecode(encoded, cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception&) {
    decoded.release();
  }
  if (decoded.empty()) {
    throw ConversionError("the MJPEG frame does not decode");
  }
  if (decoded.cols != layout.width || decoded.rows != layout.height) {
    throw ConversionError("the MJPEG frame is " + std::to_string(decoded.cols) + "x" +
                          std::to_string(decoded.rows) + ", not the negotiated " +
                          std::to_string(layout.width) + "x" + std::to_string(layout.height));
  }
  GreyImage out;
  out.saturated_pixels = cv::countNonZero(decoded == 255);
  decoded.convertTo(out.image, CV_16U, kEightBitToSixteen);
  return out;
}

}  // namespace

std::optional<std::uint32_t> fourcc_from_string(const std::string& text) {
  if (text.empty() || text.size() > 4) {
    return std::nullopt;
  }
  std::string padded = text;
  padded.resize(4, ' ');
  return v4l2_fourcc(padded[0], padded[1], padded[2], padded[3]);
}

std::string fourcc_to_string(std::uint32_t fourcc) {
  std::string text(4, ' ');
  for (int i = 0; i < 4; ++i) {
    text[i] = static_cast<char>((fourcc >> (8 * i)) & 0xFFU);
  }
  return text;
}

bool is_compressed(std::uint32_t fourcc) {
  return fourcc == V4L2_PIX_FMT_MJPEG || fourcc == V4L2_PIX_FMT_JPEG;
}

bool is_convertible(std::uint32_t fourcc) {
  return bytes_per_pixel(fourcc) > 0 || is_compressed(fourcc);
}

std::size_t bytes_per_pixel(std::uint32_t fourcc) {
  switch (fourcc) {
    case V4L2_PIX_FMT_GREY:
      return 1;
    case V4L2_PIX_FMT_YUYV:
    case V4L2_PIX_FMT_Y10:
    case V4L2_PIX_FMT_Y12:
    case V4L2_PIX_FMT_Y16:
      return 2;
    default:
      return 0;
  }
}

std::optional<std::uint32_t> preferred_format(const std::vector<std::uint32_t>& offered) {
  static constexpr std::array<std::uint32_t, 7> kOrder{
      V4L2_PIX_FMT_Y16,  V4L2_PIX_FMT_Y12,   V4L2_PIX_FMT_Y10, V4L2_PIX_FMT_GREY,
      V4L2_PIX_FMT_YUYV, V4L2_PIX_FMT_MJPEG, V4L2_PIX_FMT_JPEG};
  for (const std::uint32_t fourcc : kOrder) {
    if (std::find(offered.begin(), offered.end(), fourcc) != offered.end()) {
      return fourcc;
    }
  }
  return std::nullopt;
}

GreyImage convert_to_grey16(std::span<const std::uint8_t> data, const ImageLayout& layout) {
  const auto byte_at = [](const std::uint8_t* row, int x) -> unsigned { return row[x]; };
  const auto word_at = [](const std::uint8_t* row, int x) -> unsigned {
    return little_endian_16(row + 2 * x);
  };
  const auto masked_word_at = [](unsigned mask) {
    return [mask](const std::uint8_t* row, int x) -> unsigned {
      return little_endian_16(row + 2 * x) & mask;
    };
  };
  switch (layout.fourcc) {
    case V4L2_PIX_FMT_YUYV:  // Y0 U Y1 V: the luma is every other byte
      return convert_rows(
          data, layout, 255U, [](const std::uint8_t* row, int x) -> unsigned { return row[2 * x]; },
          times_257);
    case V4L2_PIX_FMT_GREY:
      return convert_rows(data, layout, 255U, byte_at, times_257);
    case V4L2_PIX_FMT_Y10:  // 10 bits in the low bits of a little-endian word
      return convert_rows(data, layout, 1023U, masked_word_at(0x3FFU),
                          [](unsigned c) { return widen_10(static_cast<std::uint16_t>(c)); });
    case V4L2_PIX_FMT_Y12:
      return convert_rows(data, layout, 4095U, masked_word_at(0xFFFU),
                          [](unsigned c) { return widen_12(static_cast<std::uint16_t>(c)); });
    case V4L2_PIX_FMT_Y16:
      return convert_rows(data, layout, 65535U, word_at,
                          [](unsigned c) { return static_cast<std::uint16_t>(c); });
    case V4L2_PIX_FMT_MJPEG:
    case V4L2_PIX_FMT_JPEG:
      return convert_jpeg(data, layout);
    default:
      throw ConversionError("pixel format " + fourcc_to_string(layout.fourcc) +
                            " cannot be converted");
  }
}

}  // namespace horizon::drivers::v4l2
