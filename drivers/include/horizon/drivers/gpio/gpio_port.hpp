#pragma once

// The thin seam between the GPIO backends and libgpiod: exactly the operations
// the relay bank and the operator input need. The one real implementation
// (make_libgpiod_port) calls libgpiod 1.x or 2.x, chosen at build time; the
// tests put a fake chip behind it.
//
// Failures are reported the way libgpiod reports them: std::system_error
// carrying errno. The backends turn them into HardwareFaults with the chip,
// the line and the cause, so that translation is tested against the fake.

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace horizon::drivers {

struct GpioChipInfo {
  std::string name;    // e.g. "gpiochip0"
  std::string label;   // e.g. "pinctrl-bcm2711"
  unsigned num_lines;  // valid offsets are 0 .. num_lines-1
};

struct GpioLineInfo {
  bool used = false;     // requested by another process or hogged by the kernel
  std::string consumer;  // the holder's name, often empty for kernel hogs
};

enum class GpioDirection { Input, Output };

// The chip's internal pull resistor on a line.
enum class GpioBias { AsIs, PullUp, PullDown };

// One request for a set of lines on one chip. Values are logical: with
// active_low the kernel inverts them on the wire.
struct GpioLineRequestConfig {
  std::string consumer;
  GpioDirection direction = GpioDirection::Output;
  std::vector<unsigned> offsets;
  std::vector<bool> active_low;      // one per offset
  std::vector<GpioBias> bias;        // one per offset
  std::vector<bool> initial_values;  // one per offset, outputs only
};

// Lines held by this process; released on release() or destruction.
class GpioLineRequest {
 public:
  virtual ~GpioLineRequest() = default;
  // One logical value per requested line, in the order of the offsets.
  virtual void set_values(const std::vector<bool>& values) = 0;
  virtual std::vector<bool> get_values() = 0;
  virtual void release() = 0;
};

class GpioChip {
 public:
  virtual ~GpioChip() = default;
  virtual GpioChipInfo info() = 0;
  virtual GpioLineInfo line_info(unsigned offset) = 0;
  virtual std::unique_ptr<GpioLineRequest> request_lines(const GpioLineRequestConfig& config) = 0;
};

// The machine's GPIO chips.
class GpioChipPort {
 public:
  virtual ~GpioChipPort() = default;
  // The chip character devices present, e.g. /dev/gpiochip0, in name order.
  virtual std::vector<std::string> chip_paths() = 0;
  // Throws std::system_error (ENOENT when absent, EACCES without permission).
  virtual std::unique_ptr<GpioChip> open_chip(const std::string& path) = 0;
};

// The port on the installed libgpiod.
std::unique_ptr<GpioChipPort> make_libgpiod_port();

// Helpers of the libgpiod adapters that need no chip, so they are tested here.

// The indices of the lines whose settings (polarity, bias) are equal, grouped
// in the order they first appear: libgpiod 1.x takes one set of flags per
// request, so it makes one request per group.
std::vector<std::vector<std::size_t>> group_lines_by_settings(const GpioLineRequestConfig& config);

// The GPIO chip character devices in `dir` (gpiochip0, gpiochip1, ...), in
// numeric order; both libgpiod versions list chips this way.
std::vector<std::string> gpiochip_device_paths(const std::string& dir = "/dev");

}  // namespace horizon::drivers
