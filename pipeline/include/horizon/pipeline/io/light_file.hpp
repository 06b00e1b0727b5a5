#pragma once

// The light files of RTI domes that `horizon import` reads (docs/formats.md,
// "Importing a dome capture"): relight's `.lp` text format and its `.dome`
// JSON. Both use the session's world frame: x toward the image right, y
// toward the image top, z toward the camera.

#include <filesystem>
#include <opencv2/core.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace horizon::pipeline {

// Bad import input (a light file, an image): what() names the file, and the
// line when there is one ("lights.lp:7: ...").
class ImportError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// How far a direction's length may be from 1 and still be taken as a unit
// vector (and normalised): .lp files are written with 4 to 6 decimals, so
// honest ones are within 1e-3; 0.01 leaves room for hand-edited ones while
// catching a position or an unnormalised vector.
inline constexpr double kUnitTolerance = 0.01;

enum class LightKind {
  Directions,   // unit vectors from the target centre toward each light
  PositionsMm,  // light positions in mm, origin at the target centre
};

struct LightEntry {
  std::string image;  // image file name as the light file gives it; empty in a .dome
  cv::Vec3d value;    // a unit direction or a position in mm (LightFile::kind)
  std::string where;  // for messages: "lights.lp:7" or "rig.dome: directions[3]"
};

struct LightFile {
  LightKind kind = LightKind::Directions;
  std::string format;  // "lp" or "dome"
  std::vector<LightEntry> lights;
  // The dome's diameter when a .dome gives one (domeDiameter > 0), for a hint.
  std::optional<double> dome_diameter_mm;
};

// `label` names the file in messages (normally its file name). Both throw
// ImportError on the first problem.
LightFile parse_lp(const std::string& text, const std::string& label);
LightFile parse_dome(const std::string& text, const std::string& label);

// By extension: .dome is JSON, anything else is read as .lp.
LightFile read_light_file(const std::filesystem::path& file);

}  // namespace horizon::pipeline
