#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <optional>
#include <string_view>
#include <vector>

#include "object_reader.hpp"
#include "sections.hpp"

namespace horizon::config {
namespace {

// A lamp must lie nearer its own compass direction than any neighbour's.
constexpr double kHalfSectorDeg = 22.5;
// Bench lamps stand tens of centimetres away. Outside this band the position
// was almost surely written in centimetres or metres rather than millimetres.
constexpr double kMinLampDistanceMm = 100.0;
constexpr double kMaxLampDistanceMm = 10000.0;

const std::vector<std::string_view>& standard_names() {
  static const std::vector<std::string_view> names(kLampNames.begin(), kLampNames.end());
  return names;
}

double standard_azimuth_deg(std::string_view name) {
  const auto& names = standard_names();
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name)
      return 45.0 * static_cast<double>(i);
  }
  return 0.0;
}

// Compass bearing of (x, y) seen from the camera: N = +y = 0°, E = +x = 90°.
double azimuth_deg(double x, double y) {
  const double degrees = std::atan2(x, y) * 180.0 / std::numbers::pi;
  return degrees < 0 ? degrees + 360.0 : degrees;
}

std::string_view nearest_name(double azimuth) {
  const auto index = static_cast<std::size_t>(std::lround(azimuth / 45.0)) % kLampNames.size();
  return standard_names()[index];
}

bool read_position(const Json& value, const std::string& path, Issues& issues,
                   std::array<double, 3>& out) {
  if (!value.is_array()) {
    issues.add(path, "expected an array of 3 numbers [x, y, z], got " + describe_kind(value));
    return false;
  }
  if (value.size() != 3) {
    issues.add(path, "expected 3 numbers, got " + std::to_string(value.size()));
    return false;
  }
  bool all_read = true;
  for (std::size_t i = 0; i < 3; ++i)
    all_read = read_value(value[i], index_path(path, i), issues, out[i]) && all_read;
  return all_read;
}

bool check_above_plane(double z, const std::string& path, Issues& issues) {
  const std::string where = "(z = " + format_number(z) + " mm)";
  if (z < 0)
    issues.add(path, "lamp is below the target plane " + where);
  else if (z == 0)
    issues.add(path, "lamp is on the target plane " + where + ": it must stand above it");
  return z > 0;
}

bool check_distance(const std::array<double, 3>& position, const std::string& path,
                    Issues& issues) {
  const auto [x, y, z] = position;
  const double distance = std::sqrt(x * x + y * y + z * z);
  if (distance >= kMinLampDistanceMm && distance <= kMaxLampDistanceMm)
    return true;
  issues.add(path, "lamp is " + format_number(std::round(distance)) +
                       " mm from the origin: positions are in millimetres, and a bench lamp "
                       "stands " +
                       format_number(kMinLampDistanceMm) + " to " +
                       format_number(kMaxLampDistanceMm) + " mm away");
  return false;
}

// Catches swapped names and flipped signs of x or y, the usual wiring slips.
void check_direction(const Lamp& lamp, const std::string& path, Issues& issues) {
  const auto [x, y, z] = lamp.position_mm;
  if (x == 0 && y == 0) {
    issues.add(path, "lamp " + lamp.name +
                         " stands straight above the origin (x = y = 0), so it has no direction");
    return;
  }
  const double actual = azimuth_deg(x, y);
  const double expected = standard_azimuth_deg(lamp.name);
  const double off = std::abs(std::remainder(actual - expected, 360.0));
  if (off <= kHalfSectorDeg)
    return;
  issues.add(path, "lamp " + lamp.name + " is at azimuth " + format_number(std::round(actual)) +
                       "° (toward " + std::string(nearest_name(actual)) + "), but " + lamp.name +
                       " is at " + format_number(expected) +
                       "°: check the lamp's name and the signs of x and y");
}

// One message per position: the first problem found is the one to fix.
void check_position(const Lamp& lamp, bool named, const std::string& path, Issues& issues) {
  const auto& position = lamp.position_mm;
  if (check_above_plane(position[2], path, issues) && check_distance(position, path, issues) &&
      named)
    check_direction(lamp, path, issues);
}

LampEntry read_lamp(const Json& value, const std::string& path, Issues& issues) {
  LampEntry entry;
  entry.path = path;
  ObjectReader in(value, path, issues);
  const bool named = in.required("name", entry.lamp.name, one_of(standard_names(), "lamp name"));
  const std::string position_path = in.path_of("position_mm");
  if (const Json* position = in.required_child("position_mm")) {
    if (read_position(*position, position_path, issues, entry.lamp.position_mm))
      check_position(entry.lamp, named, position_path, issues);
  }
  entry.channel_valid = in.required("relay_channel", entry.lamp.relay_channel, at_least(0));
  in.reject_unknown_keys();
  return entry;
}

void check_duplicate_names(const std::vector<LampEntry>& lamps, Issues& issues) {
  std::map<std::string, std::string> first_path_of;
  for (const auto& entry : lamps) {
    if (entry.lamp.name.empty())
      continue;  // a name that did not read is reported already
    const auto [found, inserted] = first_path_of.emplace(entry.lamp.name, entry.path);
    if (!inserted)
      issues.add(entry.path + ".name", "duplicate lamp name " + in_quotes(entry.lamp.name) +
                                           " (also " + found->second + ")");
  }
}

void check_missing_names(const std::vector<LampEntry>& lamps, const std::string& path,
                         Issues& issues) {
  std::vector<std::string_view> missing;
  for (std::string_view name : standard_names()) {
    const bool present = std::any_of(lamps.begin(), lamps.end(), [&](const LampEntry& entry) {
      return entry.lamp.name == name;
    });
    if (!present)
      missing.push_back(name);
  }
  if (!missing.empty())
    issues.add(path, std::string(missing.size() == 1 ? "missing lamp " : "missing lamps ") +
                         join_all(missing) +
                         " (a bench has all eight: N, NE, E, SE, S, SW, W, NW)");
}

}  // namespace

std::vector<LampEntry> read_lamps(const Json& value, const std::string& path, Issues& issues) {
  if (!value.is_array()) {
    issues.add(path, "expected an array of the 8 lamps, got " + describe_kind(value));
    return {};
  }
  std::vector<LampEntry> lamps;
  for (std::size_t i = 0; i < value.size(); ++i)
    lamps.push_back(read_lamp(value[i], index_path(path, i), issues));
  check_duplicate_names(lamps, issues);
  check_missing_names(lamps, path, issues);
  return lamps;
}

}  // namespace horizon::config
