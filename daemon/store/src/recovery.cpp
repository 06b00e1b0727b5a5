#include "recovery.hpp"

#include <algorithm>
#include <functional>
#include <memory>

#include "folder_record.hpp"
#include "horizon/daemon/store/ids.hpp"
#include "horizon/daemon/store/store_error.hpp"
#include "record_operations.hpp"

namespace horizon::daemon::store_detail {
namespace {

namespace fs = std::filesystem;
using Loader = std::function<std::unique_ptr<FolderRecord>(const fs::path&)>;

bool starts_with(const fs::path& path, const char* prefix) {
  return path.filename().string().starts_with(prefix);
}

// A capture the process did not finish: record what reached the disk, then
// say it was interrupted so that `resume` can complete it.
void recover_record(FolderRecord& record, const std::string& label, RecoveryReport& report) {
  if (record.state() != kCapturing)
    return;
  adopt_unrecorded_images(record, label, report);
  record.set_state(kInterrupted, std::nullopt);
  record.save();
  report.interrupted.push_back(record.name());
}

void recover_folder(const fs::path& folder, const std::string& label, const Loader& load,
                    RecoveryReport& report) {
  remove_leftover_temporaries(folder, label, report);
  std::unique_ptr<FolderRecord> record;
  try {
    record = load(folder);
  } catch (const StoreError& error) {
    report.unreadable.push_back(label + ": " + error.what());
    return;
  }
  recover_record(*record, label, report);
}

// A staging folder holds only links or copies of a calibration's images (a
// capture starts after the rename), and a .deleted- one was asked to go: both
// can be removed without losing a captured image.
void remove_leftover_file(const fs::path& file, const std::string& label, RecoveryReport& report) {
  fs::remove(file);
  report.removed_temporary.push_back(label);
  sync_directory(file.parent_path());
}

void remove_unfinished_folder(const fs::path& folder, const std::string& label,
                              RecoveryReport& report) {
  fs::remove_all(folder);
  report.removed_temporary.push_back(label);
  sync_directory(folder.parent_path());
}

void recover_kind(const fs::path& parent, const std::string& kind, const Loader& load,
                  RecoveryReport& report) {
  std::vector<fs::path> entries;
  for (const auto& entry : fs::directory_iterator(parent))
    entries.push_back(entry.path());
  std::sort(entries.begin(), entries.end());
  for (const fs::path& path : entries) {
    const std::string label = kind + "/" + path.filename().string();
    std::error_code error;
    const bool folder = fs::is_directory(fs::symlink_status(path, error));
    if (folder && (starts_with(path, kStagingPrefix) || starts_with(path, kDeletingPrefix)))
      remove_unfinished_folder(path, label, report);
    else if (!folder && is_leftover_temporary(path))
      remove_leftover_file(path, label, report);
    else if (folder && valid_id(path.filename().string()))
      recover_folder(path, label, load, report);
  }
}

void remove_root_temporaries(const fs::path& state_dir, RecoveryReport& report) {
  for (const auto& entry : fs::directory_iterator(state_dir)) {
    if (entry.is_regular_file() && is_leftover_temporary(entry.path()))
      remove_leftover_file(entry.path(), entry.path().filename().string(), report);
  }
}

}  // namespace

void build_folder(const fs::path& parent, const std::string& id,
                  const std::function<void(const fs::path&)>& build) {
  const fs::path staging = parent / (std::string(kStagingPrefix) + id);
  fs::remove_all(staging);
  try {
    create_directories_durably(staging);
    build(staging);
    rename_durably(staging, parent / id);
  } catch (...) {
    std::error_code ignored;
    fs::remove_all(staging, ignored);
    throw;
  }
}

RecoveryReport recover_state_dir(const fs::path& state_dir) {
  RecoveryReport report;
  remove_root_temporaries(state_dir, report);
  recover_kind(state_dir / "calibrations", "calibrations", &load_calibration_record, report);
  recover_kind(state_dir / "sessions", "sessions", &load_session_record, report);
  return report;
}

}  // namespace horizon::daemon::store_detail

namespace horizon::daemon {

bool RecoveryReport::empty() const {
  return interrupted.empty() && recorded_images.empty() && orphaned_images.empty() &&
         removed_temporary.empty() && unreadable.empty();
}

std::vector<std::string> RecoveryReport::lines() const {
  std::vector<std::string> lines;
  for (const auto& name : interrupted)
    lines.push_back(name +
                    " was being captured when horizond stopped; it is marked interrupted "
                    "(resume captures what is missing)");
  for (const auto& file : recorded_images)
    lines.push_back(file + " had been written but not yet recorded; it is now in the manifest");
  for (const auto& file : orphaned_images)
    lines.push_back(file + ": not a usable image, moved aside (nothing was deleted)");
  for (const auto& file : removed_temporary)
    lines.push_back(file + ": a leftover of an unfinished write, removed");
  for (const auto& problem : unreadable)
    lines.push_back(problem + " (left as it is)");
  return lines;
}

}  // namespace horizon::daemon
