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
  store->recovery_ = recover_state_dir(state_dir);
  return store;
}

SessionStore::SessionStore(fs::path state_dir, StoreOptions options, int lock_fd)
    : state_dir_(std::move(state_dir)), options_(std::move(options)), lock_fd_(lock_fd) {}

SessionStore::~SessionStore() {
  ::close(lock_fd_);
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
                     std::string("there is no ") + kind + " \"" + id + "\" in " + parent.string());
  return folder;
}

std::unique_ptr<FolderRecord> SessionStore::load_calibration(const std::string& id) const {
  return load_calibration_record(existing_folder(calibrations_dir(), id, "calibration"));
}

std::unique_ptr<FolderRecord> SessionStore::load_session(const std::string& id) const {
  return load_session_record(existing_folder(sessions_dir(), id, "session"));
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
  std::lock_guard lock(mutex_);
  require_free_space(*options_.free_space, state_dir_, calibration_bytes(request, options_.margin),
                     "a calibration");
  const auto now = options_.clock();
  const std::string id = unique_id(calibrations_dir(), request.name, now);
  build_folder(calibrations_dir(), id, [&](const fs::path& staging) {
    new_calibration_record(staging, id, iso_utc(now), request)->save();
  });
  return with_current(calibration_info(*load_calibration(id)));
}

pipeline::ImageRef SessionStore::write_calibration_image(const std::string& id,
                                                         const ImageSlot& slot,
                                                         const cv::Mat& image,
                                                         const nlohmann::json& details) {
  require_valid_id(id, "calibration");
  const Bytes png = image.empty() ? Bytes{} : encode_png(image);  // outside the lock: slow
  std::lock_guard lock(mutex_);
  auto record = load_calibration(id);
  check_image(*record, slot, image);
  return store_image(*record, slot, png, details);
}

CalibrationInfo SessionStore::complete_calibration(const std::string& id,
                                                   const nlohmann::json& checks) {
  std::lock_guard lock(mutex_);
  auto record = load_calibration(id);
  set_calibration_checks(*record, checks);
  complete(*record);
  return with_current(calibration_info(*record));
}

CalibrationInfo SessionStore::fail_calibration(const std::string& id, const Failure& failure,
                                               const nlohmann::json& checks) {
  std::lock_guard lock(mutex_);
  auto record = load_calibration(id);
  set_calibration_checks(*record, checks);
  record->set_state(kFailed, failure);
  record->save();
  return with_current(calibration_info(*record));
}

std::vector<CalibrationInfo> SessionStore::calibrations() const {
  std::lock_guard lock(mutex_);
  std::vector<CalibrationInfo> found;
  for (const auto& record : load_readable_records(calibrations_dir(), &load_calibration_record))
    found.push_back(with_current(calibration_info(*record)));
  sort_newest_first(found);
  return found;
}

CalibrationInfo SessionStore::calibration(const std::string& id) const {
  std::lock_guard lock(mutex_);
  return with_current(calibration_info(*load_calibration(id)));
}

void SessionStore::set_current_calibration(const std::string& id) {
  std::lock_guard lock(mutex_);
  auto record = load_calibration(id);
  require_state(*record, kComplete, "use");
  with_write_errors(kCurrentCalibrationFile, [&] {
    pipeline::write_file_atomically(state_dir_ / kCurrentCalibrationFile, id + "\n");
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
  std::lock_guard lock(mutex_);
  const auto id = current_calibration_id();
  if (!id)
    return std::nullopt;
  try {
    return with_current(calibration_info(*load_calibration(*id)));
  } catch (const StoreError&) {
    return std::nullopt;  // deleted or unreadable: as if none were current
  }
}

CalibrationInfo SessionStore::with_current(CalibrationInfo info) const {
  info.current = current_calibration_id() == info.id;
  return info;
}

std::chrono::seconds CalibrationInfo::age(std::chrono::system_clock::time_point now) const {
  return std::chrono::duration_cast<std::chrono::seconds>(now - created_time);
}

}  // namespace horizon::daemon
