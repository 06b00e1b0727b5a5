#pragma once

// What a V4L2 node is and which image it will deliver: QUERYCAP, ENUM_FMT and
// the S_FMT negotiation.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "device.hpp"
#include "horizon/drivers/camera.hpp"
#include "horizon/drivers/v4l2/pixel_formats.hpp"

namespace horizon::drivers::v4l2 {

struct DeviceIdentity {
  std::string card;
  std::string driver;
  std::string bus_info;
};

// VIDIOC_QUERYCAP; throws unless the node captures video and can stream.
DeviceIdentity check_capabilities(Device& device);

// VIDIOC_ENUM_FMT over the capture formats, in the driver's order.
std::vector<std::uint32_t> enumerate_formats(Device& device);

struct NegotiatedFormat {
  ImageLayout layout;
  std::size_t size_image = 0;
  int requested_width = 0;  // 0: the device's current size was kept
  int requested_height = 0;
  bool size_adjusted() const;  // the driver set another size than requested
};

// Picks the format (the configured one, which the device must offer, or the
// best it offers when none is configured), sets it with VIDIOC_S_FMT and
// returns what the driver set. A size the driver adjusted is accepted (and
// reported by the camera); another pixel format is refused.
NegotiatedFormat negotiate_format(Device& device, const std::vector<std::uint32_t>& offered,
                                  const CameraSettings& settings);

std::string format_list(const std::vector<std::uint32_t>& formats);  // "YUYV, MJPG"

}  // namespace horizon::drivers::v4l2
