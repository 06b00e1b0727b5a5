#pragma once

// The places an image can take in a session or calibration folder, named as
// in DESIGN.md's session folder.

#include <optional>
#include <string>
#include <vector>

namespace horizon::daemon {

struct ImageSlot {
  enum class Kind { White, Target, Dark, Checkerboard };
  Kind kind = Kind::Target;
  std::string lamp;  // N .. NW for White and Target, empty otherwise

  static ImageSlot white(std::string lamp) { return {Kind::White, std::move(lamp)}; }
  static ImageSlot target(std::string lamp) { return {Kind::Target, std::move(lamp)}; }
  static ImageSlot dark() { return {Kind::Dark, ""}; }
  static ImageSlot checkerboard() { return {Kind::Checkerboard, ""}; }

  // Relative to the folder: white/N.png, target/N.png, dark.png, checkerboard.png.
  std::string file() const;
  // For messages: "the white reference under lamp N", "the dark frame".
  std::string description() const;

  bool operator==(const ImageSlot&) const = default;
};

// The slot that `file` (relative, as above) stands for, or nothing.
std::optional<ImageSlot> slot_of_file(const std::string& file);

// What a session or calibration still lacks, in capture order; `resume`
// captures exactly these.
struct MissingImages {
  std::vector<std::string> white;   // lamp names
  std::vector<std::string> target;  // lamp names
  bool dark = false;
  bool checkerboard = false;

  bool empty() const { return white.empty() && target.empty() && !dark && !checkerboard; }
  std::vector<ImageSlot> slots() const;
  // "target images of lamps E, SE and the dark frame"
  std::string description() const;

  bool operator==(const MissingImages&) const = default;
};

}  // namespace horizon::daemon
