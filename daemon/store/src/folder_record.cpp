#include "folder_record.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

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

// The session folder, open for fstatat: a listing stats every image of every
// session, and a lookup from the folder walks two path components instead of
// the whole absolute path (the listing's main cost, measured on 301 sessions).
class FolderHandle {
 public:
  explicit FolderHandle(const fs::path& folder)
      : fd_(::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC)) {}
  ~FolderHandle() {
    if (fd_ >= 0)
      ::close(fd_);
  }
  FolderHandle(const FolderHandle&) = delete;
  FolderHandle& operator=(const FolderHandle&) = delete;

  // The size of the regular file `file` (relative), or nothing when it is
  // missing or not a regular file (a symlink is not followed).
  std::optional<std::uintmax_t> regular_file_size(const std::string& file) const {
    struct stat status {};
    if (fd_ < 0 || ::fstatat(fd_, file.c_str(), &status, AT_SYMLINK_NOFOLLOW) != 0 ||
        !S_ISREG(status.st_mode))
      return std::nullopt;
    return static_cast<std::uintmax_t>(status.st_size);
  }

 private:
  int fd_;
};

std::optional<std::string> image_problem(const FolderRecord& record, const FolderHandle& folder,
                                         const ImageSlot& slot, bool verify_checksum) {
  const std::optional<pipeline::ImageRef> ref = record.recorded(slot);
  if (!ref)
    return std::nullopt;
  const std::optional<std::uintmax_t> size = folder.regular_file_size(ref->file);
  if (!size)
    return ref->file + " is missing";
  const std::optional<std::uintmax_t> stored = record.recorded_bytes(slot);
  if (stored && *size != *stored)
    return ref->file + " is " + std::to_string(*size) + " bytes, " + std::to_string(*stored) +
           " when it was stored";
  if (!verify_checksum)
    return std::nullopt;
  try {
    if (pipeline::sha256_file(record.folder() / ref->file) != ref->sha256)
      return ref->file + " no longer holds the image that was stored (its sha256 differs)";
  } catch (const std::system_error& failure) {
    return ref->file + " cannot be read: " + failure.code().message();
  }
  return std::nullopt;
}

}  // namespace

std::vector<std::string> image_damage(const FolderRecord& record, bool verify_checksums) {
  const FolderHandle folder(record.folder());
  std::vector<std::string> problems;
  for (const ImageSlot& slot : record.expected_slots()) {
    if (auto problem = image_problem(record, folder, slot, verify_checksums))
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
