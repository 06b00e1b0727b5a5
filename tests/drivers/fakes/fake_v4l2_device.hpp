#pragma once

// A V4L2 capture device behind the syscall seam: the ioctl state machine of a
// UVC camera (formats, controls, mmap buffers, streaming) with real buffer
// memory, frames the test queues with known pixel patterns and steady-clock
// timestamps, fault modes, and a log of every call in order.

#include <linux/videodev2.h>

#include <chrono>
#include <cstdint>
#include <deque>
#include <map>
#include <opencv2/core.hpp>
#include <set>
#include <string>
#include <vector>

#include "horizon/drivers/v4l2/syscalls.hpp"

namespace horizon::drivers::v4l2::testing {

struct FakeControl {
  v4l2_queryctrl query{};
  int value = 0;
  std::set<std::uint32_t> menu;  // indices QUERYMENU answers, for menu controls
  bool ignores_writes = false;   // S_CTRL succeeds but the value stays (a stuck auto mode)
};

struct FakeFrame {
  std::vector<std::uint8_t> bytes;  // what the driver writes into the buffer
  std::chrono::steady_clock::time_point timestamp;
  std::uint32_t flags = V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC | V4L2_BUF_FLAG_TSTAMP_SRC_SOE;
};

inline constexpr std::uint32_t kSoeFlags =
    V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC | V4L2_BUF_FLAG_TSTAMP_SRC_SOE;
inline constexpr std::uint32_t kEofFlags =
    V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC | V4L2_BUF_FLAG_TSTAMP_SRC_EOF;

class FakeV4l2Device final : public V4l2Syscalls {
 public:
  // A uvcvideo camera offering YUYV and MJPG at 640x480 and 1280x720 with
  // exposure modes MANUAL and APERTURE_PRIORITY, EXPOSURE_ABSOLUTE 3..2047,
  // GAIN 0..255 and AUTO_WHITE_BALANCE.
  FakeV4l2Device();

  // ---- the device's make-up (set before the camera opens it) ----
  std::string path = "/dev/video0";
  std::uint32_t device_caps = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;
  std::vector<std::uint32_t> formats{V4L2_PIX_FMT_YUYV, V4L2_PIX_FMT_MJPEG};
  std::vector<cv::Size> sizes{{640, 480}, {1280, 720}};  // S_FMT picks the nearest
  std::size_t row_padding = 0;                           // bytes after each row
  std::map<std::uint32_t, FakeControl> controls;
  std::uint32_t max_buffers = 8;

  // ---- fault modes ----
  void allow_only_auto_exposure();  // EXPOSURE_AUTO menu without MANUAL
  void unplug() { unplugged_ = true; }
  int spurious_wakeups = 0;
  bool unplug_after_next_dequeue = false;  // gone while the camera holds a buffer  // polls that
                                           // report POLLIN while DQBUF finds nothing

  // ---- frames ----
  void queue_frame(FakeFrame frame) { pending_.push_back(std::move(frame)); }
  // Encodes `values` in the negotiated format (CV_8U for YUYV, GREY and MJPG;
  // CV_16U codes for Y10, Y12, Y16), honouring the negotiated bytesperline.
  void queue_pattern(const cv::Mat& values, std::chrono::steady_clock::time_point timestamp,
                     std::uint32_t flags = kSoeFlags);

  // ---- what happened ----
  std::vector<std::string> calls;  // e.g. "S_CTRL EXPOSURE_ABSOLUTE=330", in order
  const v4l2_pix_format& format() const { return format_; }
  bool streaming() const { return streaming_; }
  std::size_t mapped_buffers() const { return mapped_.size(); }
  std::size_t allocated_buffers() const { return buffers_.size(); }
  bool is_open() const { return open_; }
  int control_value(std::uint32_t id) const { return controls.at(id).value; }
  int last_poll_timeout_ms() const { return last_poll_timeout_ms_; }

  // ---- the seam ----
  int open(const std::string& path_opened, int flags) override;
  int close(int fd) override;
  int ioctl(int fd, unsigned long request, void* arg) override;
  void* mmap(std::size_t length, int prot, int flags, int fd, off_t offset) override;
  int munmap(void* address, std::size_t length) override;
  int poll(pollfd* fds, nfds_t count, int timeout_ms) override;

  static constexpr int kFd = 7;

 private:
  struct Buffer {
    std::vector<std::uint8_t> memory;
    std::uint32_t bytes_used = 0;
    std::uint32_t flags = 0;
    timeval timestamp{};
    std::uint32_t sequence = 0;
  };

  int querycap(v4l2_capability& caps);
  int enum_fmt(v4l2_fmtdesc& description);
  int set_format(v4l2_format& requested);
  int queryctrl(v4l2_queryctrl& query);
  int querymenu(v4l2_querymenu& item);
  int set_control(v4l2_control& control);
  int get_control(v4l2_control& control);
  int request_buffers(v4l2_requestbuffers& request);
  int query_buffer(v4l2_buffer& buffer);
  int queue_buffer(v4l2_buffer& buffer);
  int dequeue_buffer(v4l2_buffer& buffer);
  int stream(bool on);
  int dispatch(unsigned long request, void* arg);
  void deliver_pending();
  void apply_format(std::uint32_t fourcc, cv::Size size);

  v4l2_pix_format format_{};
  std::vector<Buffer> buffers_;
  std::deque<std::uint32_t> queued_;
  std::deque<std::uint32_t> done_;
  std::set<void*> mapped_;
  std::deque<FakeFrame> pending_;
  std::uint32_t sequence_ = 0;
  bool open_ = false;
  bool streaming_ = false;
  bool unplugged_ = false;
  bool next_dequeue_finds_nothing_ = false;
  int last_poll_timeout_ms_ = -2;
};

// The name the log uses for a control id ("EXPOSURE_AUTO").
std::string control_name(std::uint32_t id);

}  // namespace horizon::drivers::v4l2::testing
