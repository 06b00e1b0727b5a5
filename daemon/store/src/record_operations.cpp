#include "record_operations.hpp"

#include "horizon/daemon/store/store_error.hpp"
#include "horizon/pipeline/io/sha256.hpp"

namespace horizon::daemon::store_detail {

namespace fs = std::filesystem;

void check_image(const FolderRecord& record, const ImageSlot& slot, const cv::Mat& image) {
  const std::string what = slot.description() + " of " + record.name();
  if (!record.expects(slot))
    throw StoreError(StoreErrorCode::ImageRejected, what + " is not part of its plan");
  if (image.empty() || (image.type() != CV_8UC1 && image.type() != CV_16UC1))
    throw StoreError(StoreErrorCode::ImageRejected,
                     what + " must be a non-empty 8- or 16-bit greyscale image");
  const cv::Size expected = record.frame_size();
  if (!expected.empty() && image.size() != expected)
    throw StoreError(StoreErrorCode::ImageRejected, what + " is " + size_text(image.size()) +
                                                        ", but the capture's frames are " +
                                                        size_text(expected));
}

void require_state(const FolderRecord& record, const std::string& state, const std::string& doing) {
  if (record.state() == state)
    return;
  throw StoreError(StoreErrorCode::WrongState, "cannot " + doing + " " + record.name() +
                                                   ": it is " + record.state() + ", not " + state);
}

nlohmann::json with_size(nlohmann::json details, std::uintmax_t bytes) {
  if (!details.is_object())
    details = nlohmann::json::object();
  details["bytes"] = bytes;
  return details;
}

bool store_image(const DurableWriter& disk, FolderRecord& record, const ImageSlot& slot,
                 const Bytes& png, const nlohmann::json& details) {
  require_state(record, kCapturing, "store " + slot.description() + " in");
  const std::string what = slot.file() + " of " + record.name();
  const pipeline::ImageRef ref =
      put_image(disk, record.folder(), slot.file(), png, record.recorded(slot), what);
  if (record.recorded(slot) == ref)
    return false;  // a retry: the manifest already says so
  record.record(slot, ref, with_size(details, png.size()));
  return true;
}

void complete(FolderRecord& record) {
  require_state(record, kCapturing, "complete");
  const MissingImages missing = record.missing();
  if (!missing.empty())
    throw StoreError(StoreErrorCode::Incomplete,
                     record.name() + " cannot be complete: it lacks " + missing.description());
  record.set_state(kComplete, std::nullopt);
}

bool adopt_unrecorded_images(FolderRecord& record, const std::string& label,
                             RecoveryReport& report) {
  bool changed = false;
  for (const ImageSlot& slot : record.expected_slots()) {
    const fs::path path = record.folder() / slot.file();
    std::error_code error;
    if (record.recorded(slot) || !fs::is_regular_file(fs::symlink_status(path, error)))
      continue;
    const std::string name = label + "/" + slot.file();
    if (auto problem = image_file_problem(path, record.frame_size())) {
      const fs::path aside = move_aside(path);
      report.orphaned_images.push_back(name + " -> " + aside.filename().string() + " (" + *problem +
                                       ")");
      continue;
    }
    record.record(
        slot, {slot.file(), pipeline::sha256_file(path)},
        with_size({{"recovered", "found on disk after an interruption"}}, fs::file_size(path)));
    report.recorded_images.push_back(name);
    changed = true;
  }
  return changed;
}

void remove_leftover_temporaries(const fs::path& folder, const std::string& label,
                                 RecoveryReport& report) {
  std::vector<fs::path> leftovers;
  for (const auto& entry : fs::recursive_directory_iterator(folder)) {
    if (entry.is_regular_file() && is_leftover_temporary(entry.path()))
      leftovers.push_back(entry.path());
  }
  for (const auto& path : leftovers) {
    fs::remove(path);
    report.removed_temporary.push_back(label + "/" + path.lexically_relative(folder).string());
    sync_directory(path.parent_path());
  }
}

}  // namespace horizon::daemon::store_detail
