// Each validation rule, broken on its own in an otherwise valid example
// config, must yield exactly one issue with this path and message.

#include <gtest/gtest.h>

#include "config_test_support.hpp"

namespace horizon::config::testing {
namespace {

constexpr const char* kSim = "rig.sim.json";
constexpr const char* kGpio = "rig.gpio-v4l2.json";
constexpr const char* kUsb = "rig.usbrelay-libcamera.json";

struct RuleCase {
  std::string name;  // gtest name: letters, digits and underscores
  std::string example;
  std::vector<Edit> edits;
  std::string path;
  std::string message;
};

RuleCase rule(std::string name, std::string example, std::vector<Edit> edits, std::string path,
              std::string message) {
  return {std::move(name), std::move(example), std::move(edits), std::move(path),
          std::move(message)};
}

std::ostream& operator<<(std::ostream& out, const RuleCase& rule) {
  return out << rule.name;
}

class SingleRule : public ::testing::TestWithParam<RuleCase> {};

TEST_P(SingleRule, ReportsExactlyThisIssue) {
  const RuleCase& rule = GetParam();
  EXPECT_THAT(issues_of(edited(rule.example, rule.edits)),
              ::testing::ElementsAre(Issue(rule.path, rule.message)));
}

std::string name_of(const ::testing::TestParamInfo<RuleCase>& info) {
  return info.param.name;
}

const std::string kNeedsThreeNumbers = "expected an array of 3 numbers [x, y, z], got a string";

INSTANTIATE_TEST_SUITE_P(
    TopLevel, SingleRule,
    ::testing::Values(
        rule("format_missing", kSim, {erase("/format")}, "format", "missing required key"),
        rule("format_unsupported", kSim, {set("/format", "horizon-rig/2")}, "format",
             "unsupported format \"horizon-rig/2\" (this version of horizon reads horizon-rig/1)"),
        rule("format_not_a_string", kSim, {set("/format", 1)}, "format",
             "expected a string, got an integer"),
        rule("name_missing", kSim, {erase("/name")}, "name", "missing required key"),
        rule("name_empty", kSim, {set("/name", "")}, "name", "must not be empty"),
        rule("relays_missing", kSim, {erase("/relays")}, "relays", "missing required key"),
        rule("camera_missing", kSim, {erase("/camera")}, "camera", "missing required key"),
        rule("lamps_missing", kSim, {erase("/lamps")}, "lamps", "missing required key"),
        rule("state_dir_empty", kSim, {set("/state_dir", "")}, "state_dir", "must not be empty"),
        rule("state_dir_not_a_string", kSim, {set("/state_dir", true)}, "state_dir",
             "expected a string, got a boolean"),
        rule("log_level_unknown", kSim, {set("/log_level", "verbose")}, "log_level",
             "unknown log level \"verbose\" (expected trace, debug, info, warn, error, critical "
             "or off)"),
        rule("timing_not_an_object", kSim, {set("/timing", 200)}, "timing",
             "expected an object, got an integer")),
    name_of);

INSTANTIATE_TEST_SUITE_P(
    Lamps, SingleRule,
    ::testing::Values(
        rule("lamps_not_an_array", kSim, {set("/lamps", Json::object())}, "lamps",
             "expected an array of the 8 lamps, got an object"),
        rule("position_two_numbers", kSim, {set("/lamps/3/position_mm", {350.0, -350.0})},
             "lamps[3].position_mm", "expected 3 numbers, got 2"),
        rule("position_four_numbers", kSim, {set("/lamps/3/position_mm", {1, 2, 3, 4})},
             "lamps[3].position_mm", "expected 3 numbers, got 4"),
        rule("position_not_an_array", kSim, {set("/lamps/3/position_mm", "350,-350,495")},
             "lamps[3].position_mm", kNeedsThreeNumbers),
        rule("position_element_not_a_number", kSim, {set("/lamps/3/position_mm/1", "x")},
             "lamps[3].position_mm[1]", "expected a number, got a string"),
        rule("position_missing", kSim, {erase("/lamps/3/position_mm")}, "lamps[3].position_mm",
             "missing required key"),
        rule("lamp_below_plane", kSim, {set("/lamps/2/position_mm/2", -5)}, "lamps[2].position_mm",
             "lamp is below the target plane (z = -5 mm)"),
        rule("lamp_on_plane", kSim, {set("/lamps/2/position_mm/2", 0)}, "lamps[2].position_mm",
             "lamp is on the target plane (z = 0 mm): it must stand above it"),
        rule("lamp_in_wrong_direction", kSim, {set("/lamps/0/position_mm", {0.0, -495.0, 495.0})},
             "lamps[0].position_mm",
             "lamp N is at azimuth 180° (toward S), but N is at 0°: check the lamp's name and "
             "the signs of x and y"),
        rule("lamp_x_sign_flipped", kSim, {set("/lamps/2/position_mm/0", -495.0)},
             "lamps[2].position_mm",
             "lamp E is at azimuth 270° (toward W), but E is at 90°: check the lamp's name and "
             "the signs of x and y"),
        rule("lamp_position_in_centimetres", kSim,
             {set("/lamps/1/position_mm", {35.0, 35.0, 49.5})}, "lamps[1].position_mm",
             "lamp is 70 mm from the origin: positions are in millimetres, and a bench lamp stands "
             "100 to 10000 mm away"),
        rule("lamp_position_in_metres", kSim, {set("/lamps/1/position_mm", {0.35, 0.35, 0.495})},
             "lamps[1].position_mm",
             "lamp is 1 mm from the origin: positions are in millimetres, and a bench lamp stands "
             "100 to 10000 mm away"),
        rule("lamp_below_plane_is_the_only_position_issue", kSim,
             {set("/lamps/1/position_mm", {0.0, 0.0, -0.5})}, "lamps[1].position_mm",
             "lamp is below the target plane (z = -0.5 mm)"),
        rule("lamp_straight_above", kSim, {set("/lamps/0/position_mm", {0.0, 0.0, 700.0})},
             "lamps[0].position_mm",
             "lamp N stands straight above the origin (x = y = 0), so it has no direction"),
        rule("one_lamp_missing", kSim, {erase("/lamps/7")}, "lamps",
             "missing lamp NW (a bench has all eight: N, NE, E, SE, S, SW, W, NW)"),
        rule("two_lamps_missing", kSim, {erase("/lamps/6"), erase("/lamps/5")}, "lamps",
             "missing lamps SW and W (a bench has all eight: N, NE, E, SE, S, SW, W, NW)"),
        rule("relay_channel_missing", kSim, {erase("/lamps/4/relay_channel")},
             "lamps[4].relay_channel", "missing required key"),
        rule("relay_channel_negative", kSim, {set("/lamps/4/relay_channel", -1)},
             "lamps[4].relay_channel", "must be at least 0, got -1"),
        rule("relay_channel_fractional", kSim, {set("/lamps/4/relay_channel", 4.5)},
             "lamps[4].relay_channel", "expected an integer, got 4.5"),
        rule("relay_channel_shared", kSim, {set("/lamps/4/relay_channel", 1)},
             "lamps[4].relay_channel", "channel 1 is already used by lamp NE (lamps[1])"),
        rule("relay_channel_outside_sim_bank", kSim, {set("/lamps/7/relay_channel", 8)},
             "lamps[7].relay_channel",
             "channel 8 is outside the relay bank (the sim relay bank has channels 0 to 7)")),
    name_of);

INSTANTIATE_TEST_SUITE_P(
    Relays, SingleRule,
    ::testing::Values(
        rule("backend_missing", kSim, {erase("/relays/backend")}, "relays.backend",
             "missing required key"),
        rule("backend_unknown", kSim, {set("/relays/backend", "usb")}, "relays.backend",
             "unknown backend \"usb\" (expected sim, gpio or usb-hid)"),
        rule("block_of_other_backend", kSim, {set("/relays/usb-hid", {{"channels", 8}})},
             "relays.usb-hid",
             "this block is for the usb-hid backend, but relays.backend is \"sim\""),
        rule("sim_state_file_not_a_string", kSim, {set("/relays/sim/state_file", 1)},
             "relays.sim.state_file", "expected a string, got an integer"),
        rule("gpio_block_missing", kGpio, {erase("/relays/gpio")}, "relays.gpio",
             "missing required key"),
        rule("gpio_chip_missing", kGpio, {erase("/relays/gpio/chip")}, "relays.gpio.chip",
             "missing required key"),
        rule("gpio_chip_empty", kGpio, {set("/relays/gpio/chip", "")}, "relays.gpio.chip",
             "must not be empty"),
        rule("gpio_lines_missing", kGpio, {erase("/relays/gpio/lines")}, "relays.gpio.lines",
             "missing required key"),
        rule("gpio_lines_empty", kGpio, {set("/relays/gpio/lines", Json::array())},
             "relays.gpio.lines", "must list one line per relay channel, got none"),
        rule("gpio_line_negative", kGpio, {set("/relays/gpio/lines/0", -5)}, "relays.gpio.lines[0]",
             "must be at least 0, got -5"),
        rule("gpio_line_is_a_sysfs_number", kGpio, {set("/relays/gpio/lines/0", 517)},
             "relays.gpio.lines[0]",
             "line 517 looks like a global sysfs GPIO number: give the line's offset on its chip, "
             "as "
             "gpioinfo lists it (below 512)"),
        rule("gpio_line_twice", kGpio, {set("/relays/gpio/lines/3", 6)}, "relays.gpio.lines[3]",
             "line 6 is listed twice (also relays.gpio.lines[1])"),
        rule("gpio_active_low_missing", kGpio, {erase("/relays/gpio/active_low")},
             "relays.gpio.active_low", "missing required key"),
        rule("gpio_active_low_wrong_type", kGpio, {set("/relays/gpio/active_low", "yes")},
             "relays.gpio.active_low",
             "expected true, false or an array of booleans (one per line), got a string"),
        rule("gpio_active_low_too_short", kGpio, {set("/relays/gpio/active_low", {true, false})},
             "relays.gpio.active_low", "expected 8 booleans (one per line), got 2"),
        rule("gpio_active_low_element", kGpio,
             {set("/relays/gpio/active_low", {true, true, true, true, true, true, true, 0})},
             "relays.gpio.active_low[7]", "expected true or false, got an integer"),
        rule("usb_channels_not_a_board_size", kUsb, {set("/relays/usb-hid/channels", 3)},
             "relays.usb-hid.channels", "must be 1, 2, 4 or 8, got 3"),
        rule("usb_serial_too_long", kUsb, {set("/relays/usb-hid/serial", "ABCDEFG")},
             "relays.usb-hid.serial",
             "a USB HID relay board's serial has at most 5 characters, got \"ABCDEFG\"")),
    name_of);

INSTANTIATE_TEST_SUITE_P(
    Camera, SingleRule,
    ::testing::Values(
        rule("backend_unknown", kSim, {set("/camera/backend", "usb")}, "camera.backend",
             "unknown backend \"usb\" (expected sim, v4l2 or libcamera)"),
        rule("block_of_other_backend", kSim, {set("/camera/v4l2", {{"width", 640}})}, "camera.v4l2",
             "this block is for the v4l2 backend, but camera.backend is \"sim\""),
        rule("exposure_negative", kSim, {set("/camera/exposure_us", -5)}, "camera.exposure_us",
             "must be greater than 0, got -5"),
        rule("exposure_not_a_number", kSim, {set("/camera/exposure_us", "20ms")},
             "camera.exposure_us", "expected a number, got a string"),
        rule("gain_zero", kSim, {set("/camera/gain", 0)}, "camera.gain",
             "must be greater than 0, got 0"),
        rule("frames_to_average_zero", kSim, {set("/camera/frames_to_average", 0)},
             "camera.frames_to_average", "must be at least 1, got 0"),
        rule("frames_to_average_2_to_the_31", kSim,
             {set("/camera/frames_to_average", 2147483648.0)}, "camera.frames_to_average",
             "must be at most 2147483647, got 2147483648"),
        rule("response_unknown", kSim, {set("/camera/response", "log")}, "camera.response",
             R"(unknown response "log" (expected "linear", "srgb" or {"gamma": 2.2}))"),
        rule("response_bare_number", kSim, {set("/camera/response", 2.2)}, "camera.response",
             R"(expected "linear", "srgb" or {"gamma": 2.2}, got a number)"),
        rule("response_gamma_zero", kSim, {set("/camera/response", {{"gamma", 0}})},
             "camera.response.gamma", "must be greater than 0, got 0"),
        rule("response_gamma_missing", kSim, {set("/camera/response", Json::object())},
             "camera.response.gamma", "missing required key"),
        rule("black_level_one", kSim, {set("/camera/black_level", 1)}, "camera.black_level",
             "must be at least 0 and less than 1, got 1"),
        rule("black_level_negative", kSim, {set("/camera/black_level", -0.01)},
             "camera.black_level", "must be at least 0 and less than 1, got -0.01"),
        rule("sim_width_zero", kSim, {set("/camera/sim/width", 0)}, "camera.sim.width",
             "must be greater than 0, got 0"),
        rule("sim_height_negative", kSim, {set("/camera/sim/height", -1200)}, "camera.sim.height",
             "must be greater than 0, got -1200"),
        rule("sim_fov_180", kSim, {set("/camera/sim/fov_deg", 180)}, "camera.sim.fov_deg",
             "must be greater than 0 and less than 180, got 180"),
        rule("sim_fov_zero", kSim, {set("/camera/sim/fov_deg", 0)}, "camera.sim.fov_deg",
             "must be greater than 0 and less than 180, got 0"),
        rule("sim_bit_depth_11", kSim, {set("/camera/sim/bit_depth", 11)}, "camera.sim.bit_depth",
             "must be 8, 10, 12 or 16, got 11"),
        rule("sim_camera_height_zero", kSim, {set("/camera/sim/camera_height_mm", 0)},
             "camera.sim.camera_height_mm", "must be greater than 0, got 0"),
        rule("sim_noise_unknown", kSim, {set("/camera/sim/noise", "loud")}, "camera.sim.noise",
             "unknown noise level \"loud\" (expected none or realistic)"),
        rule("sim_seed_negative", kSim, {set("/camera/sim/seed", -1)}, "camera.sim.seed",
             "must be at least 0, got -1"),
        // 2^64 was converted to an unsigned 64-bit integer, which is undefined
        // (found by fuzz_rig_config, UBSan float-cast-overflow).
        rule("sim_seed_2_to_the_64", kSim, {set("/camera/sim/seed", 18446744073709551616.0)},
             "camera.sim.seed", "must be at most 18446744073709551615, got 1.84467440737e+19"),
        rule("sim_imbalance_negative", kSim, {set("/camera/sim/lamp_imbalance", -0.1)},
             "camera.sim.lamp_imbalance", "must be at least 0, got -0.1"),
        rule("sim_stray_light_negative", kSim, {set("/camera/sim/stray_light", -0.02)},
             "camera.sim.stray_light", "must be at least 0, got -0.02"),
        rule("sim_latency_negative", kSim, {set("/camera/sim/latency_ms", -30)},
             "camera.sim.latency_ms", "must be at least 0, got -30"),
        rule("sim_scene_empty", kSim, {set("/camera/sim/scene", "")}, "camera.sim.scene",
             "must not be empty"),
        rule("v4l2_block_missing", kGpio, {erase("/camera/v4l2")}, "camera.v4l2",
             "missing required key"),
        rule("v4l2_width_missing", kGpio, {erase("/camera/v4l2/width")}, "camera.v4l2.width",
             "missing required key"),
        rule("v4l2_height_zero", kGpio, {set("/camera/v4l2/height", 0)}, "camera.v4l2.height",
             "must be greater than 0, got 0"),
        rule("v4l2_device_empty", kGpio, {set("/camera/v4l2/device", "")}, "camera.v4l2.device",
             "must not be empty"),
        rule("v4l2_pixel_format_unknown", kGpio, {set("/camera/v4l2/pixel_format", "RGB3")},
             "camera.v4l2.pixel_format",
             "unknown pixel format \"RGB3\" (expected YUYV, GREY, Y16 or MJPG)"),
        rule("v4l2_discard_negative", kGpio, {set("/camera/v4l2/frames_to_discard", -1)},
             "camera.v4l2.frames_to_discard", "must be at least 0, got -1"),
        rule("libcamera_block_missing", kUsb, {erase("/camera/libcamera")}, "camera.libcamera",
             "missing required key"),
        rule("libcamera_width_negative", kUsb, {set("/camera/libcamera/width", -1)},
             "camera.libcamera.width", "must be greater than 0, got -1"),
        rule("libcamera_id_not_a_string", kUsb, {set("/camera/libcamera/camera_id", 0)},
             "camera.libcamera.camera_id", "expected a string, got an integer")),
    name_of);

INSTANTIATE_TEST_SUITE_P(
    Timing, SingleRule,
    ::testing::Values(
        rule("settle_is_a_string", kSim, {set("/timing/lamp_settle_ms", "200")},
             "timing.lamp_settle_ms", "expected an integer, got a string"),
        rule("settle_negative", kSim, {set("/timing/lamp_settle_ms", -1)}, "timing.lamp_settle_ms",
             "must be at least 0, got -1"),
        rule("settle_too_large_for_an_int", kSim, {set("/timing/lamp_settle_ms", 3e9)},
             "timing.lamp_settle_ms", "must be at most 2147483647, got 3000000000"),
        rule("max_on_zero", kSim, {set("/timing/max_lamp_on_ms", 0)}, "timing.max_lamp_on_ms",
             "must be greater than 0, got 0"),
        rule("max_on_fractional", kSim, {set("/timing/max_lamp_on_ms", 2.5)},
             "timing.max_lamp_on_ms", "expected an integer, got 2.5"),
        rule("max_lamps_on_zero", kSim, {set("/timing/max_lamps_on", 0)}, "timing.max_lamps_on",
             "must be between 1 and 8, got 0"),
        rule("max_lamps_on_more_than_the_lamps", kSim, {set("/timing/max_lamps_on", 9)},
             "timing.max_lamps_on", "must be between 1 and 8, got 9"),
        rule("max_on_shorter_than_a_capture", kSim, {set("/camera/frames_to_average", 1000)},
             "timing.max_lamp_on_ms",
             "15000 ms is too short: one capture keeps the lamp on for at least 20200 ms "
             "(settle 200 ms + 1000 frames of 20 ms), and the lamp guard would cut it off"),
        rule("max_on_counts_discarded_frames", kGpio, {set("/camera/v4l2/frames_to_discard", 450)},
             "timing.max_lamp_on_ms",
             "15000 ms is too short: one capture keeps the lamp on for at least 15282 ms "
             "(settle 300 ms + 454 frames of 33 ms), and the lamp guard would cut it off")),
    name_of);

INSTANTIATE_TEST_SUITE_P(
    Capture, SingleRule,
    ::testing::Values(rule("not_an_object", kSim, {set("/capture", 3)}, "capture",
                           "expected an object, got an integer"),
                      rule("board_one_number", kSim,
                           {set("/capture/checkerboard/inner_corners", Json::array({9}))},
                           "capture.checkerboard.inner_corners",
                           "expected two numbers [columns, rows] of inner corners, got 1"),
                      rule("board_too_few_corners", kSim,
                           {set("/capture/checkerboard/inner_corners", Json::array({9, 1}))},
                           "capture.checkerboard.inner_corners[1]", "must be at least 2, got 1"),
                      rule("board_square_zero", kSim, {set("/capture/checkerboard/square_mm", 0)},
                           "capture.checkerboard.square_mm", "must be greater than 0, got 0"),
                      rule("board_lamp_unknown", kSim, {set("/capture/checkerboard_lamp", "NNE")},
                           "capture.checkerboard_lamp",
                           "unknown lamp \"NNE\" (expected N, NE, E, SE, S, SW, W or NW)"),
                      rule("retries_negative", kSim, {set("/capture/frame_retries", -1)},
                           "capture.frame_retries", "must be between 0 and 10, got -1"),
                      rule("saturation_above_one", kSim,
                           {set("/capture/max_saturated_fraction", 2)},
                           "capture.max_saturated_fraction", "must be between 0 and 1, got 2"),
                      rule("prompt_timeout_zero", kSim, {set("/capture/prompt_timeout_s", 0)},
                           "capture.prompt_timeout_s", "must be greater than 0, got 0"),
                      rule("duty_cycle_zero", kSim, {set("/capture/max_duty_cycle", 0)},
                           "capture.max_duty_cycle", "must be between 0.01 and 1, got 0"),
                      rule("preview_below_plane", kSim, {set("/capture/preview_elevation_deg", 0)},
                           "capture.preview_elevation_deg", "must be between 1 and 90, got 0"),
                      rule("misspelt_key", kSim, {set("/capture/bulb_life_hours", 100)},
                           "capture.bulb_life_hours", "unknown key")),
    name_of);

INSTANTIATE_TEST_SUITE_P(
    Api, SingleRule,
    ::testing::Values(
        rule("port_zero", kSim, {set("/api/port", 0)}, "api.port",
             "must be between 1 and 65535, got 0"),
        rule("port_too_high", kSim, {set("/api/port", 70000)}, "api.port",
             "must be between 1 and 65535, got 70000"),
        rule("address_not_numeric", kSim, {set("/api/listen_address", "127.0.0.l")},
             "api.listen_address",
             "expected an IP address such as 127.0.0.1, ::1 or 0.0.0.0, got \"127.0.0.l\""),
        rule("open_without_token", kSim, {set("/api/listen_address", "0.0.0.0")}, "api.token_file",
             "required when listen_address is beyond loopback (\"0.0.0.0\"): the API must not be "
             "open without a token"),
        rule("lan_address_with_empty_token", kGpio,
             {set("/api/listen_address", "192.168.1.20"), set("/api/token_file", "")},
             "api.token_file",
             "required when listen_address is beyond loopback (\"192.168.1.20\"): the API must "
             "not be open without a token"),
        rule("host_names_not_an_array", kGpio, {set("/api/host_names", "bench-1.lab")},
             "api.host_names", "expected an array, got a string"),
        rule("host_name_empty", kGpio, {set("/api/host_names/0", "")}, "api.host_names[0]",
             "must not be empty")),
    name_of);

INSTANTIATE_TEST_SUITE_P(
    OperatorInput, SingleRule,
    ::testing::Values(
        rule("backend_unknown", kSim, {set("/operator_input/backend", "button")},
             "operator_input.backend", "unknown backend \"button\" (expected none, sim or gpio)"),
        rule("gpio_block_for_sim", kSim,
             {set("/operator_input/gpio", {{"chip", "gpiochip0"}, {"continue_line", 17}})},
             "operator_input.gpio",
             "this block is for the gpio backend, but operator_input.backend is \"sim\""),
        rule("gpio_block_missing", kGpio, {erase("/operator_input/gpio")}, "operator_input.gpio",
             "missing required key"),
        rule("continue_line_missing", kGpio, {erase("/operator_input/gpio/continue_line")},
             "operator_input.gpio.continue_line", "missing required key"),
        rule("continue_polarity_not_bool", kGpio,
             {set("/operator_input/gpio/continue_active_low", "yes")},
             "operator_input.gpio.continue_active_low", "expected true or false, got a string"),
        rule("button_line_is_a_sysfs_number", kGpio,
             {set("/operator_input/gpio/continue_line", 529)}, "operator_input.gpio.continue_line",
             "line 529 looks like a global sysfs GPIO number: give the line's offset on its chip, "
             "as "
             "gpioinfo lists it (below 512)"),
        rule("interlock_on_continue_line", kGpio, {set("/operator_input/gpio/interlock_line", 17)},
             "operator_input.gpio.interlock_line", "line 17 is also the continue_line"),
        rule("interlock_polarity_without_line", kGpio,
             {erase("/operator_input/gpio/interlock_line")},
             "operator_input.gpio.interlock_active_low",
             "has no effect without interlock_line (add the line, or remove this key)"),
        rule("debounce_too_long", kGpio, {set("/operator_input/gpio/debounce_ms", 5000)},
             "operator_input.gpio.debounce_ms", "must be between 0 and 1000, got 5000"),
        rule("button_on_a_relay_line", kGpio, {set("/operator_input/gpio/continue_line", 5)},
             "operator_input.gpio.continue_line",
             "line 5 of \"gpiochip0\" already drives relay channel 0 (relays.gpio.lines[0])"),
        rule("button_on_a_relay_line_chip_named_by_path", kGpio,
             {set("/operator_input/gpio/chip", "/dev/gpiochip0"),
              set("/operator_input/gpio/continue_line", 6)},
             "operator_input.gpio.continue_line",
             "line 6 of \"/dev/gpiochip0\" already drives relay channel 1 (relays.gpio.lines[1])"),
        rule("interlock_on_a_relay_line", kGpio, {set("/operator_input/gpio/interlock_line", 26)},
             "operator_input.gpio.interlock_line",
             "line 26 of \"gpiochip0\" already drives relay channel 7 (relays.gpio.lines[7])")),
    name_of);

}  // namespace
}  // namespace horizon::config::testing
