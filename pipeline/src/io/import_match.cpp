#include "import_match.hpp"

#include <algorithm>
#include <cctype>
#include <map>
#include <optional>

#include "horizon/pipeline/io/import.hpp"

namespace horizon::pipeline {
namespace fs = std::filesystem;

namespace {

bool is_image_extension(std::string extension) {
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return extension == ".jpg" || extension == ".jpeg" || extension == ".png" ||
         extension == ".tif" || extension == ".tiff";
}

// A light file may name images with a folder (relight writes bare names, other
// tools "images/IMG_01.jpg" or Windows paths): only the last component counts.
std::string base_name(const std::string& name) {
  const std::size_t slash = name.find_last_of("/\\");
  return slash == std::string::npos ? name : name.substr(slash + 1);
}

std::optional<fs::path> find_by_name(const std::string& name, const std::vector<fs::path>& files) {
  const std::string wanted = base_name(name);
  for (const auto& file : files) {
    if (file.filename().string() == wanted)
      return file;
  }
  std::optional<fs::path> by_stem;
  for (const auto& file : files) {
    if (file.stem().string() != wanted)
      continue;
    if (by_stem)
      return std::nullopt;  // "IMG_01" could be IMG_01.jpg or IMG_01.tif: not a match
    by_stem = file;
  }
  return by_stem;
}

}  // namespace

std::vector<fs::path> image_files_in(const fs::path& folder) {
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(folder)) {
    const std::string name = entry.path().filename().string();
    if (!name.starts_with(".") && entry.is_regular_file() &&
        is_image_extension(entry.path().extension().string()))
      files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

namespace io_detail {

ImageMatch match_images(const LightFile& lights, const fs::path& folder,
                        const std::string& light_label) {
  const auto files = image_files_in(folder);
  if (files.empty())
    throw ImportError(folder.string() + ": no JPEG, PNG or TIFF images in the folder");
  std::vector<std::optional<fs::path>> found;
  for (const auto& light : lights.lights)
    found.push_back(light.image.empty() ? std::nullopt : find_by_name(light.image, files));
  const auto matched = std::count_if(found.begin(), found.end(), [](const auto& f) { return f; });
  ImageMatch match;
  if (matched == static_cast<std::ptrdiff_t>(found.size())) {
    match.matched_by = "name";
    std::map<fs::path, std::string> taken;
    for (std::size_t i = 0; i < found.size(); ++i) {
      const auto [seen, inserted] = taken.emplace(*found[i], lights.lights[i].where);
      if (!inserted)
        throw ImportError(lights.lights[i].where + ": \"" + lights.lights[i].image +
                          "\" is the same image as " + seen->second + " (" +
                          found[i]->filename().string() + ")");
      match.files.push_back(*found[i]);
    }
    return match;
  }
  if (matched > 0) {
    const auto missing = std::find(found.begin(), found.end(), std::nullopt) - found.begin();
    const LightEntry& light = lights.lights[static_cast<std::size_t>(missing)];
    throw ImportError(light.where + ": image \"" + light.image + "\" is missing from " +
                      folder.string() + " (other lights' images are there, so images are " +
                      "matched by name)");
  }
  const std::string why =
      lights.format == "dome" ? "a .dome names no images" : "no name in it matches a file";
  if (files.size() != lights.lights.size())
    throw ImportError(light_label + ": lists " + std::to_string(lights.lights.size()) +
                      " lights, but " + folder.string() + " holds " + std::to_string(files.size()) +
                      " images (" + why +
                      ", so images are matched by their sorted order and the counts must agree)");
  match.matched_by = "order";
  match.files = files;
  return match;
}

}  // namespace io_detail
}  // namespace horizon::pipeline
