#pragma once

// The rig configuration: one schema for a capture bench (docs/config.md).
// These structs are settings only; runtime state lives elsewhere.

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace horizon::config {

// The eight standard lamp names in compass order; azimuth = index * 45 degrees.
inline constexpr std::array<const char*, 8> kLampNames{"N", "NE", "E", "SE", "S", "SW", "W", "NW"};

struct Lamp {
  std::string name;                     // one of kLampNames
  std::array<double, 3> position_mm{};  // world frame (DESIGN.md), z > 0
  int relay_channel = 0;                // 0-based channel of the relay bank
};

// ---- relays -------------------------------------------------------------
// The simulated bank has as many channels as there are lamps.
inline constexpr int kSimRelayChannels = 8;

struct SimRelays {
  // File standing in for the hardware's state (it outlives the daemon the way a
  // real relay board does). Empty: state kept in memory only.
  std::string state_file;
};

struct GpioRelays {
  std::string chip;              // path (/dev/gpiochip0), name (gpiochip0) or label
  std::vector<unsigned> lines;   // line offset per relay channel
  std::vector<bool> active_low;  // per line; the JSON may give one bool for all
};

struct UsbHidRelays {
  std::string serial;  // the board's 5-byte serial; empty: the only board present
  int channels = 8;    // relays on the board: 1, 2, 4 or 8
};

struct RelayConfig {
  using Params = std::variant<SimRelays, GpioRelays, UsbHidRelays>;
  std::string backend;  // "sim" | "gpio" | "usb-hid"
  Params params;
};

// Number of channels of the configured bank: 8 (sim), the number of GPIO lines,
// or the USB board's relay count. Valid relay channels are 0 .. count-1.
int relay_channel_count(const RelayConfig& relays);

// ---- camera -------------------------------------------------------------
enum class ResponseKind { Linear, Srgb, Gamma };

struct Response {
  ResponseKind kind = ResponseKind::Linear;
  double gamma = 1.0;  // used when kind == Gamma
};

enum class NoiseLevel { None, Realistic };

// The simulated lamps' reflector cone (docs/sim.md, "Lamp beams").
struct SimLampBeam {
  double angle_deg = 36.0;                      // full width at half maximum
  double edge_deg = 12.0;                       // width of the soft edge
  std::array<double, 3> aim_mm{0.0, 0.0, 0.0};  // where the lamps point
  double aim_spread_mm = 0.0;                   // each lamp misses the aim by up to this
};

struct SimCamera {
  std::string scene = "small-objects";  // preset name or path of a scene JSON file
  int width = 1600;
  int height = 1200;
  double camera_height_mm = 600.0;  // pinhole above the target plane's origin
  double fov_deg = 40.0;            // horizontal field of view
  int bit_depth = 12;               // 8, 10, 12 or 16
  NoiseLevel noise = NoiseLevel::Realistic;
  std::uint64_t seed = 1;
  double lamp_imbalance = 0.1;               // relative spread of lamp intensities
  double stray_light = 0.02;                 // ambient fraction of a lamp's irradiance
  double latency_ms = 30.0;                  // time from trigger to frame
  std::array<double, 2> tilt_deg{0.0, 0.0};  // the camera turned about x, then y
  int jpeg_quality = 0;                      // 1..100: frames pass through JPEG; 0 raw
  std::optional<SimLampBeam> lamp_beam;      // none: bare bulbs
};

struct V4l2Camera {
  std::string device = "/dev/video0";
  int width = 0;
  int height = 0;
  std::string pixel_format = "YUYV";  // YUYV | GREY | Y16 | MJPG
  int frames_to_discard = 1;          // after each lamp change, beyond the settle time
};

struct LibcameraCamera {
  std::string camera_id;  // empty: the only camera present
  int width = 0;
  int height = 0;
};

struct CameraConfig {
  using Params = std::variant<SimCamera, V4l2Camera, LibcameraCamera>;
  std::string backend;  // "sim" | "v4l2" | "libcamera"
  double exposure_us = 20000.0;
  double gain = 1.0;
  int frames_to_average = 1;
  Response response;
  double black_level = 0.0;  // in the camera's output units, scaled to 0..1 of full scale
  Params params;
};

// ---- the rest -----------------------------------------------------------
struct Timing {
  int lamp_settle_ms = 200;
  int max_lamp_on_ms = 15000;
  // Lamps the guard lets be on at once; more would overheat the target and
  // mix lighting directions (a capture needs one lamp at a time).
  int max_lamps_on = 1;
};

// The printed board of the geometry calibration (DESIGN.md step 2).
struct CheckerboardConfig {
  int inner_cols = 9;  // inner corners along a row
  int inner_rows = 6;
  double square_mm = 30.0;
};

// How the daemon runs calibrations and captures (its checks, prompts and lamp
// bookkeeping); the defaults suit a bench of 75 W halogens.
struct CaptureConfig {
  CheckerboardConfig checkerboard;
  std::string checkerboard_lamp = "N";   // the lamp lit for the checkerboard image
  int frame_retries = 2;                 // a timed-out or dropped frame is tried again
  double max_saturated_fraction = 0.01;  // of the pixels at the top code
  // A lamp brighter than the dark frame by less than this fraction of full
  // scale did not light (a dead bulb, a loose wire).
  double min_light_over_dark = 0.002;
  int prompt_timeout_s = 1800;          // the operator's time to place a target
  double calibration_warn_age_h = 168;  // older calibrations get a warning
  double bulb_life_h = 2000;            // rated halogen life, for the lamp-hours warning
  double max_duty_cycle = 0.5;          // of any duty window, per lamp
  int duty_window_s = 60;
  double preview_azimuth_deg = 22.5;  // the relit preview's novel light
  double preview_elevation_deg = 30.0;
};

struct ApiConfig {
  std::string listen_address = "127.0.0.1";
  int port = 8470;
  std::string token_file;               // required when listening beyond loopback
  std::vector<std::string> host_names;  // accepted Host headers beyond localhost
};

struct GpioOperatorInput {
  std::string chip;
  unsigned continue_line = 0;
  bool continue_active_low = true;
  std::optional<unsigned> interlock_line;
  bool interlock_active_low = true;
  int debounce_ms = 30;
};

struct OperatorInputConfig {
  std::string backend = "none";  // "none" | "sim" | "gpio"
  std::optional<GpioOperatorInput> gpio;
};

struct RigConfig {
  std::string name;
  std::vector<Lamp> lamps;  // all eight, in the order of kLampNames
  RelayConfig relays;
  CameraConfig camera;
  Timing timing;
  CaptureConfig capture;
  std::filesystem::path state_dir = "/var/lib/horizond";
  ApiConfig api;
  OperatorInputConfig operator_input;
  std::string log_level = "info";

  const Lamp& lamp(const std::string& name) const;  // throws std::out_of_range
};

}  // namespace horizon::config
