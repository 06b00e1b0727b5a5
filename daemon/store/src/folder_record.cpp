#include "folder_record.hpp"

#include <algorithm>

#include "horizon/daemon/store/ids.hpp"
#include "horizon/daemon/store/store_error.hpp"
#include "horizon/pipeline/io/sha256.hpp"

namespace horizon::daemon::store_detail {

namespace fs = std::filesystem;

MissingImages FolderRecord::missing() const {
  MissingImages missing;
  for (const ImageSlot& slot : expected_slots()) {
    if (recorded(slot))
      continue;
    switch (slot.kind) {
      case ImageSlot::Kind::White:
        missing.white.push_back(slot.lamp);
        break;
      case ImageSlot::Kind::Target:
        missing.target.push_back(slot.lamp);
        break;
      case ImageSlot::Kind::Dark:
        missing.dark = true;
        break;
      case ImageSlot::Kind::Checkerboard:
        missing.checkerboard = true;
        break;
    }
  }
  return missing;
}

bool FolderRecord::expects(const ImageSlot& slot) const {
  const auto slots = expected_slots();
  return std::find(slots.begin(), slots.end(), slot) != slots.end();
}

std::string FolderRecord::label() const {
  return folder().parent_path().filename().string() + "/" + folder().filename().string();
}

std::vector<ScannedFolder> scan_folders(const fs::path& parent, const RecordLoader& load) {
  std::vector<ScannedFolder> folders;
  for (const auto& entry : fs::directory_iterator(parent)) {
    const std::string id = entry.path().filename().string();
    if (!valid_id(id) || !entry.is_directory())
      continue;
    try {
      folders.push_back({id, load(entry.path()), ""});
    } catch (const StoreError& error) {
      folders.push_back({id, nullptr, error.what()});
    }
  }
  return folders;
}

namespace {

std::optional<std::string> image_problem(const FolderRecord& record, const ImageSlot& slot,
                                         bool verify_checksum) {
  const std::optional<pipeline::ImageRef> ref = record.recorded(slot);
  if (!ref)
    return std::nullopt;
  const fs::path path = record.folder() / ref->file;
  std::error_code error;
  if (!fs::is_regular_file(fs::symlink_status(path, error)))
    return ref->file + " is missing";
  const std::uintmax_t size = fs::file_size(path, error);
  const std::optional<std::uintmax_t> stored = record.recorded_bytes(slot);
  if (!error && stored && size != *stored)
    return ref->file + " is " + std::to_string(size) + " bytes, " + std::to_string(*stored) +
           " when it was stored";
  if (!verify_checksum)
    return std::nullopt;
  try {
    if (pipeline::sha256_file(path) != ref->sha256)
      return ref->file + " no longer holds the image that was stored (its sha256 differs)";
  } catch (const std::system_error& failure) {
    return ref->file + " cannot be read: " + failure.code().message();
  }
  return std::nullopt;
}

}  // namespace

std::vector<std::string> image_damage(const FolderRecord& record, bool verify_checksums) {
  std::vector<std::string> problems;
  for (const ImageSlot& slot : record.expected_slots()) {
    if (auto problem = image_problem(record, slot, verify_checksums))
      problems.push_back(*problem);
  }
  return problems;
}

std::string joined_problems(const std::vector<std::string>& problems) {
  std::string text;
  for (const std::string& problem : problems)
    text += (text.empty() ? "" : "; ") + problem;
  return text;
}

}  // namespace horizon::daemon::store_detail
