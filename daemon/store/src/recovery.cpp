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

fs::path staging_of(const fs::path& folder) {
  return folder.parent_path() / ("." + folder.filename().string() + "-staging");
}

fs::path replaced_of(const fs::path& folder) {
  return folder.parent_path() / ("." + folder.filename().string() + "-replaced");
}

// What a crash in replace_folder left: the staging folder goes (the maps are
// made again by resume); an old folder swapped out but not yet replaced is
// put back, else removed.
void finish_replacement(const fs::path& folder, const std::string& label, RecoveryReport& report) {
  std::error_code error;
  const fs::path staging = staging_of(folder);
  if (fs::exists(staging, error)) {
    fs::remove_all(staging);
    report.removed_temporary.push_back(label + "/" + staging.filename().string());
  }
  const fs::path replaced = replaced_of(folder);
  if (!fs::exists(replaced, error))
    return;
  if (fs::exists(folder, error)) {
    fs::remove_all(replaced);
    report.removed_temporary.push_back(label + "/" + replaced.filename().string());
  } else {
    fs::rename(replaced, folder);
  }
  sync_directory(folder.parent_path());
}

// A capture the process did not finish: record what reached the disk, then
// say it was interrupted so that `resume` can complete it. On a full disk the
// record stays in memory (a store that refused to open would help nobody).
void recover_record(std::unique_ptr<FolderRecord> record, const std::string& label,
                    const DurableWriter& disk, Recovery& recovery) {
  if (record->state() != kCapturing)
    return;
  adopt_unrecorded_images(*record, label, recovery.report);
  record->set_state(kInterrupted, std::nullopt);
  recovery.report.interrupted.push_back(record->name());
  try {
    record->save(disk);
  } catch (const StoreError& error) {
    if (error.code() != StoreErrorCode::DiskFull)
      throw;
    recovery.report.unsaved.push_back(record->name() + ": " + error.what());
    recovery.unsaved.push_back(std::move(record));
  }
}

void recover_folder(const fs::path& folder, const std::string& label, const Loader& load,
                    const DurableWriter& disk, Recovery& recovery) {
  remove_leftover_temporaries(folder, label, recovery.report);
  finish_replacement(folder / kMapsFolder, label, recovery.report);
  std::unique_ptr<FolderRecord> record;
  try {
    record = load(folder);
  } catch (const StoreError& error) {
    recovery.report.unreadable.push_back(label + ": " + error.what());
    return;
  }
  recover_record(std::move(record), label, disk, recovery);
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
                  const DurableWriter& disk, Recovery& recovery) {
  RecoveryReport& report = recovery.report;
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
      recover_folder(path, label, load, disk, recovery);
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

void replace_folder(const fs::path& folder, const std::function<void(const fs::path&)>& build) {
  const fs::path staging = staging_of(folder);
  const fs::path replaced = replaced_of(folder);
  fs::remove_all(staging);
  fs::remove_all(replaced);
  try {
    create_directories_durably(staging);
    build(staging);
    sync_directory(staging);
  } catch (...) {
    std::error_code ignored;
    fs::remove_all(staging, ignored);
    throw;
  }
  std::error_code error;
  if (fs::exists(folder, error))
    fs::rename(folder, replaced);
  fs::rename(staging, folder);
  sync_directory(folder.parent_path());
  fs::remove_all(replaced);
}

Recovery recover_state_dir(const fs::path& state_dir, const DurableWriter& disk) {
  Recovery recovery;
  remove_root_temporaries(state_dir, recovery.report);
  recover_kind(state_dir / "calibrations", "calibrations", &load_calibration_record, disk,
               recovery);
  recover_kind(state_dir / "sessions", "sessions", &load_session_record, disk, recovery);
  return recovery;
}

}  // namespace horizon::daemon::store_detail

namespace horizon::daemon {

bool RecoveryReport::empty() const {
  return interrupted.empty() && recorded_images.empty() && orphaned_images.empty() &&
         removed_temporary.empty() && unreadable.empty() && unsaved.empty();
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
  for (const auto& problem : unsaved)
    lines.push_back(problem + " (kept in memory; written as soon as there is space)");
  return lines;
}

}  // namespace horizon::daemon
