// Conversion of V4L2 buffers to CV_16UC1 grey: exact values, padding, faults.

#include <gtest/gtest.h>
#include <linux/videodev2.h>

#include <opencv2/imgcodecs.hpp>

#include "horizon/drivers/v4l2/pixel_formats.hpp"

namespace horizon::drivers::v4l2 {
namespace {

std::vector<std::uint8_t> padded_rows(const std::vector<std::vector<std::uint8_t>>& rows,
                                      std::size_t bytes_per_line) {
  std::vector<std::uint8_t> bytes;
  for (const auto& row : rows) {
    std::vector<std::uint8_t> line(bytes_per_line, 0xEE);  // padding that must not show
    std::copy(row.begin(), row.end(), line.begin());
    bytes.insert(bytes.end(), line.begin(), line.end());
  }
  return bytes;
}

cv::Mat1w expected(std::initializer_list<std::initializer_list<int>> rows) {
  cv::Mat1w out(static_cast<int>(rows.size()), static_cast<int>(rows.begin()->size()));
  int y = 0;
  for (const auto& row : rows) {
    int x = 0;
    for (const int value : row) {
      out(y, x++) = static_cast<std::uint16_t>(value);
    }
    ++y;
  }
  return out;
}

void expect_image(const cv::Mat& actual, const cv::Mat1w& wanted) {
  ASSERT_EQ(actual.type(), CV_16UC1);
  ASSERT_EQ(actual.size(), wanted.size());
  EXPECT_EQ(cv::countNonZero(actual != wanted), 0) << "got\n" << actual << "\nwanted\n" << wanted;
}

TEST(V4l2PixelFormats, YuyvTakesTheLumaBytesTimes257AndSkipsPadding) {
  // Y0 U Y1 V per pixel pair; 4 pixels = 8 bytes, bytesperline 12.
  const auto bytes =
      padded_rows({{0, 90, 1, 200, 128, 90, 255, 200}, {16, 10, 235, 20, 100, 30, 254, 40}}, 12);
  const GreyImage grey = convert_to_grey16(bytes, {V4L2_PIX_FMT_YUYV, 4, 2, 12});
  expect_image(grey.image,
               expected({{0, 257, 128 * 257, 65535}, {16 * 257, 235 * 257, 100 * 257, 254 * 257}}));
  EXPECT_EQ(grey.saturated_pixels, 1);
}

TEST(V4l2PixelFormats, GreyIsTimes257) {
  const auto bytes = padded_rows({{0, 255, 7}, {255, 1, 2}}, 5);
  const GreyImage grey = convert_to_grey16(bytes, {V4L2_PIX_FMT_GREY, 3, 2, 5});
  expect_image(grey.image, expected({{0, 65535, 7 * 257}, {65535, 257, 514}}));
  EXPECT_EQ(grey.saturated_pixels, 2);
}

TEST(V4l2PixelFormats, Y16IsLittleEndianAsIs) {
  const auto bytes = padded_rows({{0x34, 0x12, 0xFF, 0xFF}, {0x00, 0x01, 0x01, 0x00}}, 6);
  const GreyImage grey = convert_to_grey16(bytes, {V4L2_PIX_FMT_Y16, 2, 2, 6});
  expect_image(grey.image, expected({{0x1234, 65535}, {256, 1}}));
  EXPECT_EQ(grey.saturated_pixels, 1);
}

TEST(V4l2PixelFormats, Y10AndY12AreWidenedSoFullScaleIs65535) {
  // Y10: 1023 -> 65535, 512 -> 32800; the unused high bits are ignored.
  const auto y10 = padded_rows({{0xFF, 0x03, 0x00, 0x02, 0x00, 0xFC}}, 6);
  const GreyImage ten = convert_to_grey16(y10, {V4L2_PIX_FMT_Y10, 3, 1, 6});
  expect_image(ten.image, expected({{65535, 32800, 0}}));
  EXPECT_EQ(ten.saturated_pixels, 1);
  const auto y12 = padded_rows({{0xFF, 0x0F, 0x01, 0x00}}, 4);
  const GreyImage twelve = convert_to_grey16(y12, {V4L2_PIX_FMT_Y12, 2, 1, 4});
  expect_image(twelve.image, expected({{65535, 16}}));
  EXPECT_EQ(twelve.saturated_pixels, 1);
}

TEST(V4l2PixelFormats, AShortBufferIsAnIncompleteFrame) {
  // The last row needs only its pixels, not its padding: 12 + 8 = 20 bytes.
  std::vector<std::uint8_t> bytes(20, 50);
  EXPECT_NO_THROW(convert_to_grey16(bytes, {V4L2_PIX_FMT_YUYV, 4, 2, 12}));
  bytes.pop_back();
  EXPECT_THROW(convert_to_grey16(bytes, {V4L2_PIX_FMT_YUYV, 4, 2, 12}), ConversionError);
  EXPECT_THROW(convert_to_grey16(bytes, {V4L2_PIX_FMT_YUYV, 4, 2, 4}), ConversionError)
      << "bytesperline below the row's size is impossible";
}

TEST(V4l2PixelFormats, MjpegDecodesToTheLumaWithinJpegTolerance) {
  // Flat 8x8 blocks survive JPEG at quality 100 to within a code or two.
  cv::Mat1b luma(16, 24);
  for (int y = 0; y < luma.rows; ++y) {
    for (int x = 0; x < luma.cols; ++x) {
      luma(y, x) = static_cast<std::uint8_t>(std::min(255, 40 * (x / 8) + 100 * (y / 8) + 30));
    }
  }
  luma(cv::Rect(16, 8, 8, 8)).setTo(255);
  std::vector<std::uint8_t> jpeg;
  ASSERT_TRUE(cv::imencode(".jpg", luma, jpeg, {cv::IMWRITE_JPEG_QUALITY, 100}));
  const GreyImage grey = convert_to_grey16(jpeg, {V4L2_PIX_FMT_MJPEG, 24, 16, 0});
  ASSERT_EQ(grey.image.type(), CV_16UC1);
  cv::Mat wanted;
  luma.convertTo(wanted, CV_16U, 257);
  cv::Mat difference;
  cv::absdiff(grey.image, wanted, difference);
  double worst = 0;
  cv::minMaxLoc(difference, nullptr, &worst);
  EXPECT_LE(worst, 2 * 257.0);
  EXPECT_NEAR(grey.saturated_pixels, 64, 4);
  EXPECT_EQ(grey.image.at<std::uint16_t>(0, 0) % 257, 0) << "8-bit codes scaled by 257";
}

TEST(V4l2PixelFormats, AnMjpegFrameThatDoesNotDecodeOrHasAnotherSizeIsRefused) {
  const std::vector<std::uint8_t> garbage(500, 0x42);
  EXPECT_THROW(convert_to_grey16(garbage, {V4L2_PIX_FMT_MJPEG, 24, 16, 0}), ConversionError);
  std::vector<std::uint8_t> jpeg;
  cv::imencode(".jpg", cv::Mat1b(8, 8, std::uint8_t{9}), jpeg);
  EXPECT_THROW(convert_to_grey16(jpeg, {V4L2_PIX_FMT_MJPEG, 24, 16, 0}), ConversionError);
}

TEST(V4l2PixelFormats, FourccStringsAndThePreferredFormat) {
  EXPECT_EQ(fourcc_from_string("Y16"), V4L2_PIX_FMT_Y16);
  EXPECT_EQ(fourcc_from_string("Y16 "), V4L2_PIX_FMT_Y16);
  EXPECT_EQ(fourcc_from_string("YUYV"), V4L2_PIX_FMT_YUYV);
  EXPECT_EQ(fourcc_from_string("TOOLONG"), std::nullopt);
  EXPECT_EQ(fourcc_to_string(V4L2_PIX_FMT_MJPEG), "MJPG");
  EXPECT_EQ(preferred_format({V4L2_PIX_FMT_MJPEG, V4L2_PIX_FMT_YUYV}), V4L2_PIX_FMT_YUYV);
  EXPECT_EQ(preferred_format({V4L2_PIX_FMT_YUYV, V4L2_PIX_FMT_GREY}), V4L2_PIX_FMT_GREY);
  EXPECT_EQ(preferred_format({V4L2_PIX_FMT_MJPEG}), V4L2_PIX_FMT_MJPEG);
  EXPECT_EQ(preferred_format({V4L2_PIX_FMT_NV12}), std::nullopt);
}

}  // namespace
}  // namespace horizon::drivers::v4l2
