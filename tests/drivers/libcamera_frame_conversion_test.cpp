// Conversion of libcamera buffers to CV_16UC1 grey, full scale 65535, with
// hand-packed buffers of each supported layout.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <vector>

#include "horizon/drivers/hardware_fault.hpp"
#include "horizon/drivers/libcamera/frame_conversion.hpp"

namespace horizon::drivers {
namespace {

using ::testing::HasSubstr;

AppliedStream stream_of(const std::string& format, int width, int height, int stride,
                        bool full_range = true) {
  AppliedStream stream;
  stream.status = ConfigurationStatus::Valid;
  stream.pixel_format = format;
  stream.width = width;
  stream.height = height;
  stream.stride = stride;
  stream.buffer_count = 1;
  stream.full_range = full_range;
  return stream;
}

std::vector<std::uint16_t> row_of(const cv::Mat& image, int y = 0) {
  return {image.ptr<std::uint16_t>(y), image.ptr<std::uint16_t>(y) + image.cols};
}

TEST(LibcameraFrameConversion, SupportsMonoRawAndLumaFormatsOnly) {
  for (const char* format :
       {"R8", "R10", "R12", "R16", "R10_CSI2P", "R12_CSI2P", "YUV420", "YVU420", "NV12", "NV21"}) {
    EXPECT_TRUE(is_supported_grey_format(format)) << format;
  }
  for (const char* format : {"SRGGB10_CSI2P", "SBGGR12", "XRGB8888", "YUYV", "MJPEG"}) {
    EXPECT_FALSE(is_supported_grey_format(format)) << format;
  }
  EXPECT_TRUE(is_mono_raw_format("R10_CSI2P"));
  EXPECT_FALSE(is_mono_raw_format("YUV420"));
}

TEST(LibcameraFrameConversion, LumaIsTimes257AndTheStridePaddingIsIgnored) {
  // Two rows of 3 pixels, stride 4: the fourth byte of each row is padding.
  const std::vector<std::uint8_t> plane{0, 128, 255, 0xEE, 1, 2, 3, 0xEE};
  const cv::Mat image = convert_to_grey16(plane, stream_of("YUV420", 3, 2, 4), "cam");
  ASSERT_EQ(image.type(), CV_16UC1);
  EXPECT_EQ(row_of(image, 0), (std::vector<std::uint16_t>{0, 32896, 65535}));
  EXPECT_EQ(row_of(image, 1), (std::vector<std::uint16_t>{257, 514, 771}));
  EXPECT_EQ(count_saturated(image), 1);
}

TEST(LibcameraFrameConversion, LimitedRangeLumaIsStretchedFrom16To235) {
  const std::vector<std::uint8_t> plane{10, 16, 126, 235, 240};
  const cv::Mat image = convert_to_grey16(plane, stream_of("NV12", 5, 1, 5, false), "cam");
  EXPECT_EQ(row_of(image), (std::vector<std::uint16_t>{0, 0, 32917, 65535, 65535}));
  EXPECT_EQ(count_saturated(image), 2);
}

TEST(LibcameraFrameConversion, R8IsTimes257EvenWhenTheStreamSaysLimitedRange) {
  const std::vector<std::uint8_t> plane{200, 16};
  const cv::Mat image = convert_to_grey16(plane, stream_of("R8", 2, 1, 2, false), "cam");
  EXPECT_EQ(row_of(image), (std::vector<std::uint16_t>{51400, 4112}));
}

TEST(LibcameraFrameConversion, UnpackedRawWordsAreScaledToFullScale) {
  const std::vector<std::uint8_t> r10{0xFF, 0x03, 0x00, 0x01, 0x00, 0x00};
  EXPECT_EQ(row_of(convert_to_grey16(r10, stream_of("R10", 3, 1, 6), "cam")),
            (std::vector<std::uint16_t>{65535, 16400, 0}));
  const std::vector<std::uint8_t> r12{0xFF, 0x0F, 0x00, 0x08};
  EXPECT_EQ(row_of(convert_to_grey16(r12, stream_of("R12", 2, 1, 4), "cam")),
            (std::vector<std::uint16_t>{65535, 32776}));
  const std::vector<std::uint8_t> r16{0x34, 0x12, 0xFF, 0xFF};
  EXPECT_EQ(row_of(convert_to_grey16(r16, stream_of("R16", 2, 1, 4), "cam")),
            (std::vector<std::uint16_t>{0x1234, 65535}));
}

TEST(LibcameraFrameConversion, BitsAboveTheDepthOfAWordAreIgnored) {
  const std::vector<std::uint8_t> r10{0xFF, 0xFF, 0x01, 0xFC};
  EXPECT_EQ(row_of(convert_to_grey16(r10, stream_of("R10", 2, 1, 4), "cam")),
            (std::vector<std::uint16_t>{65535, 64}));
}

TEST(LibcameraFrameConversion, Csi2Packed10BitIsUnpacked) {
  // Pixels 1023, 0, 512, 3: high bytes, then the low 2 bits of each, pixel 0 lowest.
  const std::vector<std::uint8_t> plane{0xFF, 0x00, 0x80, 0x00, 0xC3};
  const cv::Mat image = convert_to_grey16(plane, stream_of("R10_CSI2P", 4, 1, 5), "cam");
  EXPECT_EQ(row_of(image), (std::vector<std::uint16_t>{65535, 0, 32800, 192}));
}

TEST(LibcameraFrameConversion, Csi2Packed12BitIsUnpacked) {
  // Pixels 4095, 2048, 1: high bytes, then the low nibbles, pixel 0 lowest.
  const std::vector<std::uint8_t> plane{0xFF, 0x80, 0x0F, 0x00, 0x00, 0x01};
  const cv::Mat image = convert_to_grey16(plane, stream_of("R12_CSI2P", 3, 1, 6), "cam");
  EXPECT_EQ(row_of(image), (std::vector<std::uint16_t>{65535, 32776, 16}));
}

TEST(LibcameraFrameConversion, AShortBufferIsAnIoErrorNamingTheCamera) {
  const std::vector<std::uint8_t> plane(7, 0);
  try {
    convert_to_grey16(plane, stream_of("R8", 4, 2, 4), "imx296");
    FAIL() << "no fault";
  } catch (const HardwareFault& fault) {
    EXPECT_EQ(fault.code(), FaultCode::IoError);
    EXPECT_THAT(fault.what(), HasSubstr("'imx296' delivered a short buffer (7 bytes, 8 needed)"));
  }
}

TEST(LibcameraFrameConversion, AStrideShorterThanARowIsAnIoError) {
  const std::vector<std::uint8_t> plane(64, 0);
  EXPECT_THROW(convert_to_grey16(plane, stream_of("R10", 4, 2, 4), "cam"), HardwareFault);
}

TEST(LibcameraFrameConversion, BayerIsNotGrey) {
  const std::vector<std::uint8_t> plane(64, 0);
  try {
    convert_to_grey16(plane, stream_of("SRGGB10", 4, 2, 8), "cam");
    FAIL() << "no fault";
  } catch (const HardwareFault& fault) {
    EXPECT_EQ(fault.code(), FaultCode::Unsupported);
    EXPECT_THAT(fault.what(), HasSubstr("SRGGB10"));
  }
}

}  // namespace
}  // namespace horizon::drivers
