#pragma once

// The readers of each section of a rig config, and the checks that span
// sections. Each records its issues and returns what it could read.

#include <string>
#include <vector>

#include "horizon/config/rig_config.hpp"
#include "issues.hpp"
#include "wording.hpp"

namespace horizon::config {

// A lamp with the path it was read from, so later checks can point at it.
struct LampEntry {
  Lamp lamp;
  std::string path;            // "lamps[3]"
  bool channel_valid = false;  // relay_channel read as a non-negative integer
};

std::vector<LampEntry> read_lamps(const Json& value, const std::string& path, Issues& issues);
RelayConfig read_relays(const Json& value, const std::string& path, Issues& issues);
CameraConfig read_camera(const Json& value, const std::string& path, Issues& issues);
Response read_response(const Json& value, const std::string& path, Issues& issues);
Timing read_timing(const Json& value, const std::string& path, Issues& issues);
CaptureConfig read_capture(const Json& value, const std::string& path, Issues& issues);
ApiConfig read_api(const Json& value, const std::string& path, Issues& issues);
OperatorInputConfig read_operator_input(const Json& value, const std::string& path, Issues& issues);

// Cross-section checks; call each only with sections that read cleanly.
void check_distinct_channels(const std::vector<LampEntry>& lamps, Issues& issues);
void check_channels_in_bank(const std::vector<LampEntry>& lamps, const RelayConfig& relays,
                            Issues& issues);
void check_gpio_line_conflicts(const RelayConfig& relays, const OperatorInputConfig& input,
                               Issues& issues);
void check_lamp_on_time(const CameraConfig& camera, const Timing& timing, Issues& issues);

}  // namespace horizon::config
