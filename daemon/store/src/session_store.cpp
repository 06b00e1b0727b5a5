// The store's set-up, its shared helpers and the calibration sets.

#include "horizon/daemon/store/session_store.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <fstream>

#include "folder_record.hpp"
#include "horizon/daemon/store/ids.hpp"
#include "horizon/daemon/store/store_error.hpp"
#include "horizon/pipeline/io/atomic_file.hpp"
#include "record_operations.hpp"
#include "recovery.hpp"
#include "store_files.hpp"

namespace horizon::daemon {
namespace {

namespace fs = std::filesystem;
using namespace store_detail;

constexpr const char* kCurrentCalibrationFile = "current-calibration";
constexpr const char* kLockFile = ".lock";

// flock, not a pid file: the kernel drops the lock when the holder dies, even by kill -9.
int lock_state_dir(const fs::path& state_dir) {
  const fs::path file = state_dir / kLockFile;
  const int fd = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0)
    throw StoreError(StoreErrorCode::Io, "cannot open the lock file " + file.string() + ": " +
                                             std::generic_category().message(errno));
  if (::flock(fd, LOCK_EX | LOCK_NB) == 0)
    return fd;
  const int error = errno;
  ::close(fd);
  if (error == EWOULDBLOCK)
    throw StoreError(StoreErrorCode::StateDirBusy,
                     "another horizond is using the state directory " + state_dir.string() +
                         " (it holds " + file.string() + "); stop it or use another --state-dir");
  throw StoreError(StoreErrorCode::Io,
                   "cannot lock " + file.string() + ": " + std::generic_category().message(error));
}

std::uintmax_t calibration_bytes(const NewCalibration& request, const SpaceMargin& margin) {
  const int images = static_cast<int>(request.lamps.size()) + (request.dark ? 1 : 0) +
                     (request.checkerboard ? 1 : 0);
  return estimate_bytes(request.frame_size, images, 0, margin);
}

}  // namespace

std::unique_ptr<SessionStore> SessionStore::open(const fs::path& state_dir, StoreOptions options) {
  create_directories_durably(state_dir / "calibrations");
  create_directories_durably(state_dir / "sessions");
  const int lock_fd = lock_state_dir(state_dir);
  std::unique_ptr<SessionStore> store(new SessionStore(state_dir, std::move(options), lock_fd));
  Recovery recovery = recover_state_dir(state_dir, store->disk_);
  store->recovery_ = std::move(recovery.report);
  for (auto& record : recovery.unsaved) {
    const fs::path folder = record->folder();
    store->unsaved_[folder] = std::move(record);
  }
  return store;
}

SessionStore::SessionStore(fs::path state_dir, StoreOptions options, int lock_fd)
    : state_dir_(std::move(state_dir)),
      options_(std::move(options)),
      disk_(options_.file_writer, options_.free_space, state_dir_),
      lock_fd_(lock_fd) {}

SessionStore::~SessionStore() {
  ::close(lock_fd_);
}

// ---- the one way in: lock, unsaved records, messages ----------------------

void SessionStore::locked(const std::function<void()>& operation) const {
  std::lock_guard lock(mutex_);
  write_unsaved();
  try {
    operation();
  } catch (const StoreError& error) {
    throw StoreError(error.code(), relative(error.what()));
  }
}

std::string SessionStore::relative(const std::string& message) const {
  // The store's own messages name record files relative to the state
  // directory already; this catches the file system's (a folder that could
  // not be fsynced, renamed, ...), so no absolute path reaches the API.
  std::string text = message;
  const std::string root = state_dir_.string();
  if (!state_dir_.is_absolute() || root.size() < 2)
    return text;  // relative already (and too short to find without hitting words)
  for (const std::string& prefix : {root + "/", root}) {
    const std::string replacement = prefix == root ? "the state directory" : "";
    for (std::size_t at = text.find(prefix); at != std::string::npos;
         at = text.find(prefix, at + replacement.size()))
      text.replace(at, prefix.size(), replacement);
  }
  return text;
}

SessionStore::Record SessionStore::load_record(const fs::path& folder, const Loader& load) const {
  const auto held = unsaved_.find(folder);
  if (held != unsaved_.end())
    return held->second->clone();
  return load(folder);
}

void SessionStore::save_fact(const FolderRecord& record) const {
  try {
    record.save(disk_);
    unsaved_.erase(record.folder());
  } catch (const StoreError& error) {
    if (error.code() == StoreErrorCode::DiskFull)
      unsaved_[record.folder()] = record.clone();
    throw;
  }
}

void SessionStore::save_change(const FolderRecord& record) const {
  record.save(disk_);
  unsaved_.erase(record.folder());
}

void SessionStore::write_unsaved() const {
  for (auto held = unsaved_.begin(); held != unsaved_.end();) {
    std::error_code error;
    if (!fs::is_directory(held->first, error)) {
      held = unsaved_.erase(held);  // removed by hand meanwhile: nothing left to write into
      continue;
    }
    try {
      held->second->save(disk_);
      held = unsaved_.erase(held);
    } catch (const StoreError&) {
      ++held;  // still no room: kept, and tried again at the next call
    }
  }
}

fs::path SessionStore::calibrations_dir() const {
  return state_dir_ / "calibrations";
}

fs::path SessionStore::sessions_dir() const {
  return state_dir_ / "sessions";
}

fs::path SessionStore::existing_folder(const fs::path& parent, const std::string& id,
                                       const char* kind) const {
  require_valid_id(id, kind);
  const fs::path folder = parent / id;
  std::error_code error;
  if (!fs::is_directory(fs::symlink_status(folder, error)))
    throw StoreError(StoreErrorCode::NotFound,
                     std::string("there is no ") + kind + " \"" + id + "\" in the state directory");
  return folder;
}

SessionStore::Record SessionStore::load_calibration(const std::string& id) const {
  return load_record(existing_folder(calibrations_dir(), id, "calibration"),
                     &load_calibration_record);
}

SessionStore::Record SessionStore::load_session(const std::string& id) const {
  return load_record(existing_folder(sessions_dir(), id, "session"), &load_session_record);
}

// Two captures started within the same second get -2, -3, ...
std::string SessionStore::unique_id(const fs::path& parent, const std::string& name,
                                    std::chrono::system_clock::time_point when) const {
  const std::string base = make_id(when, name);
  std::string id = base;
  std::error_code error;
  for (int n = 2; fs::exists(parent / id, error); ++n)
    id = base + "-" + std::to_string(n);
  require_valid_id(id, "new");  // the suffix can push a long name past the limit
  return id;
}

// ---- calibration sets -----------------------------------------------------

CalibrationInfo SessionStore::create_calibration(const NewCalibration& request) {
  if (request.frame_size.empty())
    throw StoreError(StoreErrorCode::ImageRejected, "a calibration needs the camera's frame size");
  CalibrationInfo info;
  locked([&] {
    require_free_space(*options_.free_space, state_dir_,
                       calibration_bytes(request, options_.margin), "a calibration");
    const auto now = options_.clock();
    const std::string id = unique_id(calibrations_dir(), request.name, now);
    build_folder(calibrations_dir(), id, [&](const fs::path& staging) {
      new_calibration_record(staging, id, iso_utc(now), request)->save(disk_);
    });
    info = with_current(calibration_info(*load_calibration(id)));
  });
  return info;
}

pipeline::ImageRef SessionStore::write_calibration_image(const std::string& id,
                                                         const ImageSlot& slot,
                                                         const cv::Mat& image,
                                                         const nlohmann::json& details) {
  require_valid_id(id, "calibration");
  const Bytes png = image.empty() ? Bytes{} : encode_png(image);  // outside the lock: slow
  pipeline::ImageRef ref;
  locked([&] {
    auto record = load_calibration(id);
    check_image(*record, slot, image);
    if (store_image(disk_, *record, slot, png, details))
      save_fact(*record);
    ref = *record->recorded(slot);
  });
  return ref;
}

CalibrationInfo SessionStore::complete_calibration(const std::string& id,
                                                   const nlohmann::json& checks) {
  CalibrationInfo info;
  locked([&] {
    auto record = load_calibration(id);
    set_calibration_checks(*record, checks);
    complete(*record);
    save_change(*record);
    info = with_current(calibration_info(*record));
  });
  return info;
}

CalibrationInfo SessionStore::fail_calibration(const std::string& id, const Failure& failure,
                                               const nlohmann::json& checks) {
  CalibrationInfo info;
  locked([&] {
    auto record = load_calibration(id);
    set_calibration_checks(*record, checks);
    record->set_state(kFailed, failure);
    save_fact(*record);
    info = with_current(calibration_info(*record));
  });
  return info;
}

CalibrationInfo SessionStore::calibration_of(const ScannedFolder& folder) const {
  if (!folder.record)
    return with_current(unreadable_info<CalibrationInfo>(folder.id, calibrations_dir() / folder.id,
                                                         relative(folder.problem)));
  return with_current(calibration_info(*folder.record));
}

std::vector<CalibrationInfo> SessionStore::calibrations() const {
  std::vector<CalibrationInfo> found;
  locked([&] {
    const Loader load = [this](const fs::path& folder) {
      return load_record(folder, &load_calibration_record);
    };
    for (const ScannedFolder& folder : scan_folders(calibrations_dir(), load))
      found.push_back(calibration_of(folder));
    sort_newest_first(found);
  });
  return found;
}

CalibrationInfo SessionStore::calibration(const std::string& id) const {
  CalibrationInfo info;
  locked([&] { info = calibration_locked(id); });
  return info;
}

ScannedFolder SessionStore::scan_one(const fs::path& folder, const Loader& load) const {
  ScannedFolder scanned{folder.filename().string(), nullptr, ""};
  try {
    scanned.record = load_record(folder, load);
  } catch (const StoreError& error) {
    if (error.code() != StoreErrorCode::Unreadable)
      throw;
    scanned.problem = error.what();
  }
  return scanned;
}

CalibrationInfo SessionStore::calibration_locked(const std::string& id) const {
  const fs::path folder = existing_folder(calibrations_dir(), id, "calibration");
  return calibration_of(scan_one(folder, &load_calibration_record));
}

void SessionStore::set_current_calibration(const std::string& id) {
  locked([&] {
    auto record = load_calibration(id);
    require_state(*record, kComplete, "use");
    disk_.write(state_dir_ / kCurrentCalibrationFile, id + "\n", kCurrentCalibrationFile);
  });
}

std::optional<std::string> SessionStore::current_calibration_id() const {
  std::ifstream in(state_dir_ / kCurrentCalibrationFile);
  std::string id;
  if (!(in >> id) || !valid_id(id))
    return std::nullopt;
  return id;
}

std::optional<CalibrationInfo> SessionStore::current_calibration() const {
  std::optional<CalibrationInfo> current;
  locked([&] {
    const auto id = current_calibration_id();
    if (!id)
      return;
    try {
      current = calibration_locked(*id);
    } catch (const StoreError& error) {
      if (error.code() != StoreErrorCode::NotFound)
        throw;  // deleted: as if none were current
    }
  });
  return current;
}

CalibrationInfo SessionStore::with_current(CalibrationInfo info) const {
  info.current = current_calibration_id() == info.id;
  return info;
}

std::chrono::seconds CalibrationInfo::age(std::chrono::system_clock::time_point now) const {
  return std::chrono::duration_cast<std::chrono::seconds>(now - created_time);
}

}  // namespace horizon::daemon
