#pragma once

// Which image file goes with which light of a light file.

#include <filesystem>
#include <string>
#include <vector>

#include "horizon/pipeline/io/light_file.hpp"

namespace horizon::pipeline::io_detail {

struct ImageMatch {
  std::vector<std::filesystem::path> files;  // one per light, in the light file's order
  std::string matched_by;                    // "name" or "order"
};

// By name when every light's file name (its last path component; or its
// stem, when the light file leaves the extension out) is a file of `folder`;
// by order of the sorted file names when none is; an ImportError naming the
// light file's line when only some are, or when matching by order finds
// another number of images than lights.
ImageMatch match_images(const LightFile& lights, const std::filesystem::path& folder,
                        const std::string& light_label);

}  // namespace horizon::pipeline::io_detail
