#include <array>
#include <string_view>

#include "object_reader.hpp"
#include "sections.hpp"

namespace horizon::config {
namespace {

constexpr std::array<std::string_view, 8> kLampNameViews{"N", "NE", "E", "SE",
                                                         "S", "SW", "W", "NW"};

// "inner_corners": [cols, rows], as DESIGN.md's session.json writes it.
void read_inner_corners(const Json& value, const std::string& path, Issues& issues,
                        CheckerboardConfig& board) {
  std::vector<int> corners;
  if (!read_array(value, path, issues, corners, at_least(2)))
    return;
  if (corners.size() != 2) {
    issues.add(path, "expected two numbers [columns, rows] of inner corners, got " +
                         std::to_string(corners.size()));
    return;
  }
  board.inner_cols = corners[0];
  board.inner_rows = corners[1];
}

CheckerboardConfig read_checkerboard(const Json& value, const std::string& path, Issues& issues) {
  CheckerboardConfig board;
  ObjectReader in(value, path, issues);
  if (const Json* corners = in.child("inner_corners"))
    read_inner_corners(*corners, in.path_of("inner_corners"), issues, board);
  in.optional("square_mm", board.square_mm, above(0));
  in.reject_unknown_keys();
  return board;
}

}  // namespace

CaptureConfig read_capture(const Json& value, const std::string& path, Issues& issues) {
  CaptureConfig capture;
  ObjectReader in(value, path, issues);
  if (const Json* board = in.child("checkerboard"))
    capture.checkerboard = read_checkerboard(*board, in.path_of("checkerboard"), issues);
  in.optional("checkerboard_lamp", capture.checkerboard_lamp, one_of(kLampNameViews, "lamp"));
  in.optional("frame_retries", capture.frame_retries, between(0, 10));
  in.optional("max_saturated_fraction", capture.max_saturated_fraction, between(0, 1));
  in.optional("min_light_over_dark", capture.min_light_over_dark, strictly_between(0, 1));
  in.optional("prompt_timeout_s", capture.prompt_timeout_s, above(0));
  in.optional("calibration_warn_age_h", capture.calibration_warn_age_h, above(0));
  in.optional("bulb_life_h", capture.bulb_life_h, above(0));
  in.optional("max_duty_cycle", capture.max_duty_cycle, between(0.01, 1));
  in.optional("duty_window_s", capture.duty_window_s, above(0));
  in.optional("preview_azimuth_deg", capture.preview_azimuth_deg, at_least_and_below(0, 360));
  in.optional("preview_elevation_deg", capture.preview_elevation_deg, between(1, 90));
  in.reject_unknown_keys();
  return capture;
}

}  // namespace horizon::config
