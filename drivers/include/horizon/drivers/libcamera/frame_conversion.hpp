#pragma once

// Converting a libcamera buffer to the Camera interface's frame: CV_16UC1 grey,
// 65535 the sensor's full scale, camera response not undone.
//
// Supported: the luma plane of YUV420, YVU420, NV12 and NV21 (x257, or
// stretched from 16-235 when the stream is limited range), and mono raw R8,
// R10, R12, R16 (little-endian 16-bit words) and R10_CSI2P, R12_CSI2P (MIPI
// packed). Bayer raw is not grey and is refused.

#include <cstdint>
#include <opencv2/core.hpp>
#include <span>
#include <string>

#include "horizon/drivers/libcamera/still_camera_port.hpp"

namespace horizon::drivers {

bool is_supported_grey_format(const std::string& pixel_format);
bool is_mono_raw_format(const std::string& pixel_format);

// Throws HardwareFault(IoError) when the plane is shorter than the stream's
// stride x height, naming `camera`.
cv::Mat convert_to_grey16(std::span<const std::uint8_t> plane, const AppliedStream& stream,
                          const std::string& camera);

int count_saturated(const cv::Mat& grey16);  // pixels at 65535

}  // namespace horizon::drivers
