#include "fake_v4l2_device.hpp"

#include <fcntl.h>
#include <sys/mman.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <opencv2/imgcodecs.hpp>

#include "horizon/drivers/v4l2/pixel_formats.hpp"

namespace horizon::drivers::v4l2::testing {

namespace {

constexpr off_t kBufferSpacing = 1 << 24;  // offsets the driver hands out for mmap

int fail(int error) {
  errno = error;
  return -1;
}

FakeControl integer_control(std::uint32_t id, int minimum, int maximum, int step, int value,
                            std::uint32_t type = V4L2_CTRL_TYPE_INTEGER) {
  FakeControl control;
  control.query.id = id;
  control.query.type = type;
  control.query.minimum = minimum;
  control.query.maximum = maximum;
  control.query.step = step;
  control.query.default_value = value;
  control.value = value;
  return control;
}

timeval timeval_of(std::chrono::steady_clock::time_point time) {
  const auto since = std::chrono::duration_cast<std::chrono::microseconds>(time.time_since_epoch());
  timeval out{};
  out.tv_sec = static_cast<time_t>(since.count() / 1000000);
  out.tv_usec = static_cast<suseconds_t>(since.count() % 1000000);
  return out;
}

// Bytes in a row, then padding bytes 0xA5 up to bytesperline.
template <typename PutPixel>
std::vector<std::uint8_t> encode_rows(const v4l2_pix_format& format, std::size_t pixel_bytes,
                                      PutPixel put) {
  std::vector<std::uint8_t> bytes(format.bytesperline * format.height, 0xA5);
  for (std::uint32_t y = 0; y < format.height; ++y) {
    std::uint8_t* row = bytes.data() + y * format.bytesperline;
    for (std::uint32_t x = 0; x < format.width; ++x) {
      put(row + x * pixel_bytes, static_cast<int>(x), static_cast<int>(y));
    }
  }
  return bytes;
}

std::vector<std::uint8_t> encode(const cv::Mat& values, const v4l2_pix_format& format) {
  switch (format.pixelformat) {
    case V4L2_PIX_FMT_YUYV:  // chroma bytes vary so a converter that reads them shows
      return encode_rows(format, 2, [&](std::uint8_t* at, int x, int y) {
        at[0] = values.at<std::uint8_t>(y, x);
        at[1] = static_cast<std::uint8_t>(x % 2 == 0 ? 40 + y : 200 - y);
      });
    case V4L2_PIX_FMT_GREY:
      return encode_rows(format, 1, [&](std::uint8_t* at, int x, int y) {
        at[0] = values.at<std::uint8_t>(y, x);
      });
    case V4L2_PIX_FMT_Y10:
    case V4L2_PIX_FMT_Y12:
    case V4L2_PIX_FMT_Y16:
      return encode_rows(format, 2, [&](std::uint8_t* at, int x, int y) {
        const std::uint16_t code = values.at<std::uint16_t>(y, x);
        at[0] = static_cast<std::uint8_t>(code & 0xFF);
        at[1] = static_cast<std::uint8_t>(code >> 8);
      });
    case V4L2_PIX_FMT_MJPEG: {
      std::vector<std::uint8_t> jpeg;
      cv::imencode(".jpg", values, jpeg, {cv::IMWRITE_JPEG_QUALITY, 100});
      return jpeg;
    }
    default:
      throw std::logic_error("the fake cannot encode " + fourcc_to_string(format.pixelformat));
  }
}

}  // namespace

std::string control_name(std::uint32_t id) {
  switch (id) {
    case V4L2_CID_EXPOSURE_AUTO:
      return "EXPOSURE_AUTO";
    case V4L2_CID_EXPOSURE_ABSOLUTE:
      return "EXPOSURE_ABSOLUTE";
    case V4L2_CID_GAIN:
      return "GAIN";
    case V4L2_CID_AUTOGAIN:
      return "AUTOGAIN";
    case V4L2_CID_AUTO_WHITE_BALANCE:
      return "AUTO_WHITE_BALANCE";
    default:
      return "CID_" + std::to_string(id);
  }
}

FakeV4l2Device::FakeV4l2Device() {
  FakeControl mode = integer_control(V4L2_CID_EXPOSURE_AUTO, 0, 3, 1,
                                     V4L2_EXPOSURE_APERTURE_PRIORITY, V4L2_CTRL_TYPE_MENU);
  mode.menu = {V4L2_EXPOSURE_MANUAL, V4L2_EXPOSURE_APERTURE_PRIORITY};  // as uvcvideo offers
  controls[V4L2_CID_EXPOSURE_AUTO] = mode;
  controls[V4L2_CID_EXPOSURE_ABSOLUTE] =
      integer_control(V4L2_CID_EXPOSURE_ABSOLUTE, 3, 2047, 1, 250);
  controls[V4L2_CID_GAIN] = integer_control(V4L2_CID_GAIN, 0, 255, 1, 32);
  controls[V4L2_CID_AUTO_WHITE_BALANCE] =
      integer_control(V4L2_CID_AUTO_WHITE_BALANCE, 0, 1, 1, 1, V4L2_CTRL_TYPE_BOOLEAN);
}

void FakeV4l2Device::allow_only_auto_exposure() {
  controls[V4L2_CID_EXPOSURE_AUTO].menu = {V4L2_EXPOSURE_APERTURE_PRIORITY};
}

void FakeV4l2Device::queue_pattern(const cv::Mat& values,
                                   std::chrono::steady_clock::time_point timestamp,
                                   std::uint32_t flags) {
  queue_frame({encode(values, format_), timestamp, flags});
}

int FakeV4l2Device::open(const std::string& path_opened, int flags) {
  calls.push_back("open " + path_opened);
  if (path_opened != path || unplugged_) {
    return fail(ENOENT);
  }
  if ((flags & O_ACCMODE) != O_RDWR || (flags & O_NONBLOCK) == 0) {
    return fail(EINVAL);  // the camera relies on non-blocking DQBUF
  }
  if (format_.width == 0) {
    apply_format(formats.front(), sizes.front());
  }
  open_ = true;
  return kFd;
}

int FakeV4l2Device::close(int fd) {
  calls.push_back("close");
  if (fd != kFd || !open_) {
    return fail(EBADF);
  }
  open_ = false;
  return 0;
}

int FakeV4l2Device::ioctl(int fd, unsigned long request, void* arg) {
  if (fd != kFd || !open_) {
    return fail(EBADF);
  }
  return dispatch(request, arg);
}

int FakeV4l2Device::dispatch(unsigned long request, void* arg) {
  switch (request) {
    case VIDIOC_QUERYCAP:
      return querycap(*static_cast<v4l2_capability*>(arg));
    case VIDIOC_ENUM_FMT:
      return enum_fmt(*static_cast<v4l2_fmtdesc*>(arg));
    case VIDIOC_G_FMT:
      calls.emplace_back("G_FMT");
      static_cast<v4l2_format*>(arg)->fmt.pix = format_;
      return unplugged_ ? fail(ENODEV) : 0;
    case VIDIOC_S_FMT:
      return set_format(*static_cast<v4l2_format*>(arg));
    case VIDIOC_QUERYCTRL:
      return queryctrl(*static_cast<v4l2_queryctrl*>(arg));
    case VIDIOC_QUERYMENU:
      return querymenu(*static_cast<v4l2_querymenu*>(arg));
    case VIDIOC_S_CTRL:
      return set_control(*static_cast<v4l2_control*>(arg));
    case VIDIOC_G_CTRL:
      return get_control(*static_cast<v4l2_control*>(arg));
    case VIDIOC_REQBUFS:
      return request_buffers(*static_cast<v4l2_requestbuffers*>(arg));
    case VIDIOC_QUERYBUF:
      return query_buffer(*static_cast<v4l2_buffer*>(arg));
    case VIDIOC_QBUF:
      return queue_buffer(*static_cast<v4l2_buffer*>(arg));
    case VIDIOC_DQBUF:
      return dequeue_buffer(*static_cast<v4l2_buffer*>(arg));
    case VIDIOC_STREAMON:
      return stream(true);
    case VIDIOC_STREAMOFF:
      return stream(false);
    default:
      calls.push_back("ioctl " + std::to_string(request));
      return fail(ENOTTY);
  }
}

int FakeV4l2Device::querycap(v4l2_capability& caps) {
  calls.emplace_back("QUERYCAP");
  if (unplugged_) {
    return fail(ENODEV);
  }
  caps = v4l2_capability{};
  std::strncpy(reinterpret_cast<char*>(caps.driver), "uvcvideo", sizeof caps.driver);
  std::strncpy(reinterpret_cast<char*>(caps.card), "Fake UVC Camera", sizeof caps.card);
  std::strncpy(reinterpret_cast<char*>(caps.bus_info), "usb-fake-1.2", sizeof caps.bus_info);
  // The whole device also has a metadata node; this node is what device_caps says.
  caps.capabilities = device_caps | V4L2_CAP_META_CAPTURE | V4L2_CAP_DEVICE_CAPS;
  caps.device_caps = device_caps;
  return 0;
}

int FakeV4l2Device::enum_fmt(v4l2_fmtdesc& description) {
  calls.push_back("ENUM_FMT " + std::to_string(description.index));
  if (unplugged_) {
    return fail(ENODEV);
  }
  if (description.type != V4L2_BUF_TYPE_VIDEO_CAPTURE || description.index >= formats.size()) {
    return fail(EINVAL);
  }
  description.pixelformat = formats[description.index];
  description.flags = is_compressed(description.pixelformat) ? V4L2_FMT_FLAG_COMPRESSED : 0;
  return 0;
}

void FakeV4l2Device::apply_format(std::uint32_t fourcc, cv::Size size) {
  format_ = v4l2_pix_format{};
  format_.pixelformat = fourcc;
  format_.width = static_cast<std::uint32_t>(size.width);
  format_.height = static_cast<std::uint32_t>(size.height);
  format_.field = V4L2_FIELD_NONE;
  if (is_compressed(fourcc)) {
    format_.bytesperline = 0;
    format_.sizeimage = format_.width * format_.height * 2;  // room for any JPEG of it
  } else {
    format_.bytesperline =
        static_cast<std::uint32_t>(format_.width * bytes_per_pixel(fourcc) + row_padding);
    format_.sizeimage = format_.bytesperline * format_.height;
  }
}

// Like a real driver: an unknown format becomes the first one offered, the size
// the nearest one the sensor has.
int FakeV4l2Device::set_format(v4l2_format& requested) {
  v4l2_pix_format& pix = requested.fmt.pix;
  calls.push_back("S_FMT " + fourcc_to_string(pix.pixelformat) + " " + std::to_string(pix.width) +
                  "x" + std::to_string(pix.height));
  if (unplugged_) {
    return fail(ENODEV);
  }
  if (requested.type != V4L2_BUF_TYPE_VIDEO_CAPTURE) {
    return fail(EINVAL);
  }
  if (streaming_ || !buffers_.empty()) {
    return fail(EBUSY);
  }
  const bool offered = std::find(formats.begin(), formats.end(), pix.pixelformat) != formats.end();
  const auto distance = [&](const cv::Size& size) {
    return std::abs(size.width - static_cast<int>(pix.width)) +
           std::abs(size.height - static_cast<int>(pix.height));
  };
  const cv::Size nearest = *std::min_element(
      sizes.begin(), sizes.end(),
      [&](const cv::Size& a, const cv::Size& b) { return distance(a) < distance(b); });
  apply_format(offered ? pix.pixelformat : formats.front(), nearest);
  pix = format_;
  return 0;
}

int FakeV4l2Device::queryctrl(v4l2_queryctrl& query) {
  calls.push_back("QUERYCTRL " + control_name(query.id));
  if (unplugged_) {
    return fail(ENODEV);
  }
  const auto found = controls.find(query.id);
  if (found == controls.end()) {
    return fail(EINVAL);
  }
  query = found->second.query;
  return 0;
}

int FakeV4l2Device::querymenu(v4l2_querymenu& item) {
  calls.push_back("QUERYMENU " + control_name(item.id) + " " + std::to_string(item.index));
  if (unplugged_) {
    return fail(ENODEV);
  }
  const auto found = controls.find(item.id);
  if (found == controls.end() || found->second.menu.count(item.index) == 0) {
    return fail(EINVAL);
  }
  std::strncpy(reinterpret_cast<char*>(item.name), "Mode", sizeof item.name);
  return 0;
}

int FakeV4l2Device::set_control(v4l2_control& control) {
  calls.push_back("S_CTRL " + control_name(control.id) + "=" + std::to_string(control.value));
  if (unplugged_) {
    return fail(ENODEV);
  }
  const auto found = controls.find(control.id);
  if (found == controls.end()) {
    return fail(EINVAL);
  }
  FakeControl& target = found->second;
  if (control.value < target.query.minimum || control.value > target.query.maximum) {
    return fail(ERANGE);
  }
  if (!target.menu.empty() && target.menu.count(static_cast<std::uint32_t>(control.value)) == 0) {
    return fail(EINVAL);
  }
  if (!target.ignores_writes) {
    target.value = control.value;
  }
  return 0;
}

int FakeV4l2Device::get_control(v4l2_control& control) {
  calls.push_back("G_CTRL " + control_name(control.id));
  if (unplugged_) {
    return fail(ENODEV);
  }
  const auto found = controls.find(control.id);
  if (found == controls.end()) {
    return fail(EINVAL);
  }
  control.value = found->second.value;
  return 0;
}

int FakeV4l2Device::request_buffers(v4l2_requestbuffers& request) {
  calls.push_back("REQBUFS " + std::to_string(request.count));
  if (unplugged_) {
    return fail(ENODEV);
  }
  if (request.memory != V4L2_MEMORY_MMAP || request.type != V4L2_BUF_TYPE_VIDEO_CAPTURE) {
    return fail(EINVAL);
  }
  if (streaming_ || !mapped_.empty()) {
    return fail(EBUSY);  // buffers still mapped or in use cannot be freed
  }
  buffers_.clear();
  queued_.clear();
  done_.clear();
  request.count = std::min(request.count, max_buffers);
  buffers_.resize(request.count);
  for (Buffer& buffer : buffers_) {
    buffer.memory.assign(format_.sizeimage, 0);
  }
  return 0;
}

int FakeV4l2Device::query_buffer(v4l2_buffer& buffer) {
  calls.push_back("QUERYBUF " + std::to_string(buffer.index));
  if (unplugged_) {
    return fail(ENODEV);
  }
  if (buffer.index >= buffers_.size()) {
    return fail(EINVAL);
  }
  buffer.length = static_cast<std::uint32_t>(buffers_[buffer.index].memory.size());
  buffer.m.offset = static_cast<std::uint32_t>(buffer.index * kBufferSpacing);
  return 0;
}

int FakeV4l2Device::queue_buffer(v4l2_buffer& buffer) {
  calls.push_back("QBUF " + std::to_string(buffer.index));
  if (unplugged_) {
    return fail(ENODEV);
  }
  const bool already = std::find(queued_.begin(), queued_.end(), buffer.index) != queued_.end() ||
                       std::find(done_.begin(), done_.end(), buffer.index) != done_.end();
  if (buffer.index >= buffers_.size() || buffer.memory != V4L2_MEMORY_MMAP || already) {
    return fail(EINVAL);
  }
  queued_.push_back(buffer.index);
  return 0;
}

void FakeV4l2Device::deliver_pending() {
  while (streaming_ && !pending_.empty() && !queued_.empty()) {
    Buffer& buffer = buffers_[queued_.front()];
    const FakeFrame& frame = pending_.front();
    const std::size_t size = std::min(frame.bytes.size(), buffer.memory.size());
    std::copy_n(frame.bytes.begin(), size, buffer.memory.begin());
    buffer.bytes_used = static_cast<std::uint32_t>(size);
    buffer.flags = frame.flags;
    buffer.timestamp = timeval_of(frame.timestamp);
    buffer.sequence = sequence_++;
    done_.push_back(queued_.front());
    queued_.pop_front();
    pending_.pop_front();
  }
}

int FakeV4l2Device::dequeue_buffer(v4l2_buffer& buffer) {
  calls.emplace_back("DQBUF");
  if (unplugged_) {
    return fail(ENODEV);
  }
  if (!streaming_ || buffer.memory != V4L2_MEMORY_MMAP) {
    return fail(EINVAL);
  }
  if (next_dequeue_finds_nothing_) {
    next_dequeue_finds_nothing_ = false;
    return fail(EAGAIN);
  }
  deliver_pending();
  if (done_.empty()) {
    return fail(EAGAIN);
  }
  const std::uint32_t index = done_.front();
  done_.pop_front();
  const Buffer& filled = buffers_[index];
  buffer.index = index;
  buffer.bytesused = filled.bytes_used;
  buffer.flags = filled.flags;
  buffer.timestamp = filled.timestamp;
  buffer.sequence = filled.sequence;
  buffer.field = V4L2_FIELD_NONE;
  buffer.length = static_cast<std::uint32_t>(filled.memory.size());
  unplugged_ = unplugged_ || unplug_after_next_dequeue;
  return 0;
}

int FakeV4l2Device::stream(bool on) {
  calls.emplace_back(on ? "STREAMON" : "STREAMOFF");
  if (unplugged_) {
    return fail(ENODEV);
  }
  if (on && buffers_.empty()) {
    return fail(EINVAL);
  }
  streaming_ = on;
  if (!on) {  // STREAMOFF takes every buffer back from the driver
    queued_.clear();
    done_.clear();
  }
  return 0;
}

void* FakeV4l2Device::mmap(std::size_t length, int prot, int flags, int fd, off_t offset) {
  const auto index = static_cast<std::size_t>(offset / kBufferSpacing);
  calls.push_back("mmap " + std::to_string(index));
  if (fd != kFd || (flags & MAP_SHARED) == 0 || (prot & PROT_READ) == 0) {
    errno = EINVAL;
    return MAP_FAILED;
  }
  if (unplugged_) {
    errno = ENODEV;
    return MAP_FAILED;
  }
  if (offset % kBufferSpacing != 0 || index >= buffers_.size() ||
      length > buffers_[index].memory.size()) {
    errno = EINVAL;
    return MAP_FAILED;
  }
  void* address = buffers_[index].memory.data();
  mapped_.insert(address);
  return address;
}

int FakeV4l2Device::munmap(void* address, std::size_t /*length*/) {
  for (std::size_t index = 0; index < buffers_.size(); ++index) {
    if (buffers_[index].memory.data() == address) {
      calls.push_back("munmap " + std::to_string(index));
    }
  }
  return mapped_.erase(address) == 1 ? 0 : fail(EINVAL);
}

// Returns at once: a frame is there or it is not; "no frame" is the timeout.
int FakeV4l2Device::poll(pollfd* fds, nfds_t count, int timeout_ms) {
  calls.emplace_back("poll");
  last_poll_timeout_ms_ = timeout_ms;
  if (count != 1 || fds[0].fd != kFd) {
    return fail(EINVAL);
  }
  fds[0].revents = 0;
  if (unplugged_) {
    fds[0].revents = POLLERR | POLLHUP;
    return 1;
  }
  if (!streaming_) {
    fds[0].revents = POLLERR;
    return 1;
  }
  if (spurious_wakeups > 0) {
    --spurious_wakeups;
    next_dequeue_finds_nothing_ = true;
    fds[0].revents = POLLIN;
    return 1;
  }
  deliver_pending();
  if (done_.empty()) {
    return 0;
  }
  fds[0].revents = POLLIN | POLLRDNORM;
  return 1;
}

}  // namespace horizon::drivers::v4l2::testing
