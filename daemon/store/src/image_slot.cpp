#include "horizon/daemon/store/image_slot.hpp"

#include <array>

#include "horizon/pipeline/io/directions.hpp"
#include "horizon/pipeline/io/session.hpp"

namespace horizon::daemon {
namespace {

// "N", "N and E", "N, E and S"
std::string joined(const std::vector<std::string>& names) {
  std::string text;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0)
      text += i + 1 == names.size() ? " and " : ", ";
    text += names[i];
  }
  return text;
}

std::optional<std::string> lamp_of(const std::string& file, const std::string& folder) {
  const std::string prefix = folder + "/";
  const std::string suffix = ".png";
  if (!file.starts_with(prefix) || !file.ends_with(suffix))
    return std::nullopt;
  std::string lamp = file.substr(prefix.size(), file.size() - prefix.size() - suffix.size());
  if (!pipeline::standard_azimuth_deg(lamp))
    return std::nullopt;
  return lamp;
}

}  // namespace

std::string ImageSlot::file() const {
  switch (kind) {
    case Kind::White:
      return pipeline::default_white_file(lamp);
    case Kind::Target:
      return pipeline::default_target_file(lamp);
    case Kind::Dark:
      return pipeline::kDefaultDarkFile;
    case Kind::Checkerboard:
      return pipeline::kDefaultCheckerboardFile;
  }
  return "";
}

std::string ImageSlot::description() const {
  switch (kind) {
    case Kind::White:
      return "the white reference under lamp " + lamp;
    case Kind::Target:
      return "the target under lamp " + lamp;
    case Kind::Dark:
      return "the dark frame";
    case Kind::Checkerboard:
      return "the checkerboard image";
  }
  return "";
}

std::optional<ImageSlot> slot_of_file(const std::string& file) {
  if (file == pipeline::kDefaultDarkFile)
    return ImageSlot::dark();
  if (file == pipeline::kDefaultCheckerboardFile)
    return ImageSlot::checkerboard();
  if (auto lamp = lamp_of(file, "white"))
    return ImageSlot::white(*lamp);
  if (auto lamp = lamp_of(file, "target"))
    return ImageSlot::target(*lamp);
  return std::nullopt;
}

std::vector<ImageSlot> MissingImages::slots() const {
  std::vector<ImageSlot> slots;
  for (const auto& lamp : white)
    slots.push_back(ImageSlot::white(lamp));
  if (dark)
    slots.push_back(ImageSlot::dark());
  if (checkerboard)
    slots.push_back(ImageSlot::checkerboard());
  for (const auto& lamp : target)
    slots.push_back(ImageSlot::target(lamp));
  return slots;
}

std::string MissingImages::description() const {
  std::vector<std::string> parts;
  if (!white.empty())
    parts.push_back("white references of lamp" + std::string(white.size() > 1 ? "s " : " ") +
                    joined(white));
  if (!target.empty())
    parts.push_back("target images of lamp" + std::string(target.size() > 1 ? "s " : " ") +
                    joined(target));
  if (dark)
    parts.push_back("the dark frame");
  if (checkerboard)
    parts.push_back("the checkerboard image");
  return parts.empty() ? "nothing" : joined(parts);
}

}  // namespace horizon::daemon
