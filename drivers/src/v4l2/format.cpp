#include "format.hpp"

#include <linux/videodev2.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <iterator>

namespace horizon::drivers::v4l2 {

namespace {

std::string text_of(const __u8* bytes, std::size_t size) {
  const auto* chars = reinterpret_cast<const char*>(bytes);
  return std::string(chars, strnlen(chars, size));
}

HardwareFault unsupported(const std::string& message) {
  return HardwareFault(FaultCode::Unsupported, message);
}

void check_capture_caps(std::uint32_t caps, const std::string& path) {
  if ((caps & V4L2_CAP_VIDEO_CAPTURE) == 0) {
    if ((caps & V4L2_CAP_META_CAPTURE) != 0) {
      throw HardwareFault(FaultCode::DeviceNotFound,
                          path +
                              " is a camera's metadata node, not its video node; set "
                              "camera.v4l2.device to the video node (v4l2-ctl "
                              "--list-devices lists both; it is usually the first)");
    }
    if ((caps & V4L2_CAP_VIDEO_CAPTURE_MPLANE) != 0) {
      throw unsupported("the camera " + path +
                        " only offers multi-planar capture, which the v4l2 backend does not "
                        "support; use the libcamera backend for it");
    }
    throw HardwareFault(FaultCode::DeviceNotFound,
                        path + " is not a video capture device; check camera.v4l2.device");
  }
  if ((caps & V4L2_CAP_STREAMING) == 0) {
    throw unsupported("the camera " + path +
                      " cannot stream into memory buffers (no V4L2_CAP_STREAMING)");
  }
}

std::uint32_t chosen_format(const std::vector<std::uint32_t>& offered,
                            const CameraSettings& settings, const std::string& path) {
  if (settings.pixel_format.empty()) {
    std::vector<std::uint32_t> usable;
    std::copy_if(offered.begin(), offered.end(), std::back_inserter(usable), is_convertible);
    if (const auto best = preferred_format(usable)) {
      return *best;
    }
    throw unsupported("the camera " + path + " offers no format the v4l2 backend can read (" +
                      format_list(offered) + "); it reads YUYV, GREY, Y10, Y12, Y16 and MJPG");
  }
  const auto wanted = fourcc_from_string(settings.pixel_format);
  if (!wanted || !is_convertible(*wanted)) {
    throw unsupported("camera.v4l2.pixel_format '" + settings.pixel_format +
                      "' is not a format the v4l2 backend reads (YUYV, GREY, Y10, Y12, Y16, "
                      "MJPG)");
  }
  if (std::find(offered.begin(), offered.end(), *wanted) == offered.end()) {
    throw unsupported("the camera " + path + " does not offer pixel format " +
                      fourcc_to_string(*wanted) + " (it offers " + format_list(offered) +
                      "); set camera.v4l2.pixel_format to one of them");
  }
  return *wanted;
}

}  // namespace

DeviceIdentity check_capabilities(Device& device) {
  v4l2_capability caps{};
  if (device.ioctl(VIDIOC_QUERYCAP, &caps) < 0) {
    if (errno == ENOTTY || errno == EINVAL) {
      throw HardwareFault(FaultCode::DeviceNotFound,
                          device.path() + " is not a V4L2 device; check camera.v4l2.device");
    }
    throw fault_from_errno(errno, device.path(), "VIDIOC_QUERYCAP");
  }
  // Since Linux 3.3 `capabilities` describes the whole physical device;
  // device_caps describes this node, which is the one we stream from.
  const bool per_node = (caps.capabilities & V4L2_CAP_DEVICE_CAPS) != 0;
  check_capture_caps(per_node ? caps.device_caps : caps.capabilities, device.path());
  return {text_of(caps.card, sizeof caps.card), text_of(caps.driver, sizeof caps.driver),
          text_of(caps.bus_info, sizeof caps.bus_info)};
}

std::vector<std::uint32_t> enumerate_formats(Device& device) {
  std::vector<std::uint32_t> formats;
  for (__u32 index = 0;; ++index) {
    v4l2_fmtdesc description{};
    description.index = index;
    description.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (device.ioctl(VIDIOC_ENUM_FMT, &description) < 0) {
      if (errno == EINVAL) {
        return formats;  // past the last format
      }
      throw fault_from_errno(errno, device.path(), "VIDIOC_ENUM_FMT");
    }
    formats.push_back(description.pixelformat);
  }
}

bool NegotiatedFormat::size_adjusted() const {
  return requested_width > 0 &&
         (requested_width != layout.width || requested_height != layout.height);
}

NegotiatedFormat negotiate_format(Device& device, const std::vector<std::uint32_t>& offered,
                                  const CameraSettings& settings) {
  const std::uint32_t fourcc = chosen_format(offered, settings, device.path());
  // Starting from the current format keeps the fields we do not set sensible.
  v4l2_format format{};
  format.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  device.ioctl_or_throw(VIDIOC_G_FMT, &format, "VIDIOC_G_FMT");
  NegotiatedFormat out;
  if (settings.width > 0 && settings.height > 0) {
    out.requested_width = settings.width;
    out.requested_height = settings.height;
    format.fmt.pix.width = static_cast<__u32>(settings.width);
    format.fmt.pix.height = static_cast<__u32>(settings.height);
  }
  format.fmt.pix.pixelformat = fourcc;
  format.fmt.pix.field = V4L2_FIELD_NONE;
  format.fmt.pix.bytesperline = 0;  // the driver's choice, padding included
  format.fmt.pix.sizeimage = 0;
  device.ioctl_or_throw(VIDIOC_S_FMT, &format, "VIDIOC_S_FMT");
  const v4l2_pix_format& set = format.fmt.pix;
  if (set.pixelformat != fourcc) {
    throw unsupported("the camera " + device.path() + " did not accept pixel format " +
                      fourcc_to_string(fourcc) + " (its driver set " +
                      fourcc_to_string(set.pixelformat) + ")");
  }
  if (set.field != V4L2_FIELD_NONE && set.field != V4L2_FIELD_ANY) {
    throw unsupported("the camera " + device.path() +
                      " delivers interlaced fields, which photometry cannot use");
  }
  out.layout.fourcc = set.pixelformat;
  out.layout.width = static_cast<int>(set.width);
  out.layout.height = static_cast<int>(set.height);
  // Some old drivers leave bytesperline 0 for packed formats.
  out.layout.bytes_per_line =
      std::max<std::size_t>(set.bytesperline, set.width * bytes_per_pixel(fourcc));
  out.size_image = set.sizeimage;
  return out;
}

std::string format_list(const std::vector<std::uint32_t>& formats) {
  if (formats.empty()) {
    return "none";
  }
  std::string text;
  for (const std::uint32_t fourcc : formats) {
    text += (text.empty() ? "" : ", ") + fourcc_to_string(fourcc);
  }
  return text;
}

}  // namespace horizon::drivers::v4l2
