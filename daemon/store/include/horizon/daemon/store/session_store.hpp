#pragma once

// The crash-safe session store of horizond, under the state directory
// (config::RigConfig::state_dir, default /var/lib/horizond):
//
//   STATE/.lock                      held (flock) while a store is open
//   STATE/current-calibration        the id of the set new sessions use
//   STATE/calibrations/<id>/         calibration.json, white/<LAMP>.png,
//                                    dark.png, checkerboard.png
//   STATE/sessions/<id>/             a self-contained session folder (DESIGN.md):
//                                    session.json, white/<LAMP>.png, checkerboard.png
//                                    (the calibration's, hard-linked or copied),
//                                    calibration/dark.png (the calibration's dark),
//                                    dark.png, target/<LAMP>.png, maps/
//
// Every file is written atomically (temporary file, fsync, rename, fsync of
// the folder); new folders are built under a hidden staging name and renamed
// into place, so a crash never leaves a half-made one. An image is never
// replaced once stored, and the manifest is rewritten after every image.
// Files are hard-linked between a calibration and its sessions, which is safe
// only because nothing is ever modified in place: every write is a rename.
//
// One process at a time: open() takes the state directory's lock. The store
// is safe to share between threads (the sequencer and the API's workers).
//
// A full disk loses no truth: when a manifest cannot be written after an
// image was stored, or to record a job's end (failed, interrupted), the store
// keeps the changed record in memory, reports it as it is, and writes it at
// the start of its next call that finds room. Requests (resume, complete) are
// refused instead and change nothing.
//
// Errors and reasons name files relative to the state directory
// ("sessions/ID/session.json"), never by absolute path.

#include <chrono>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "horizon/daemon/store/disk_space.hpp"
#include "horizon/daemon/store/durable_writer.hpp"
#include "horizon/daemon/store/file_system_seams.hpp"
#include "horizon/daemon/store/image_slot.hpp"
#include "horizon/daemon/store/records.hpp"
#include "horizon/pipeline/io/session.hpp"

namespace horizon::daemon {

struct StoreOptions {
  std::shared_ptr<const FreeSpaceProbe> free_space = system_free_space();
  std::shared_ptr<const HardLinker> hard_linker = system_hard_linker();
  std::shared_ptr<const FileWriter> file_writer = system_file_writer();
  std::function<std::chrono::system_clock::time_point()> clock = [] {
    return std::chrono::system_clock::now();
  };
  SpaceMargin margin;
};

namespace store_detail {
class FolderRecord;
struct ScannedFolder;
}  // namespace store_detail

class SessionStore {
 public:
  // Creates the layout when missing, takes the lock (StoreError StateDirBusy
  // when another process holds it) and recovers from whatever a crash left:
  // sessions and calibrations still `capturing` become `interrupted`, leftover
  // temporary files and staging folders are removed, and an image on disk that
  // the manifest does not list yet is recorded (when it is a readable image of
  // the right size) or renamed to <name>.orphan. See recovery().
  static std::unique_ptr<SessionStore> open(const std::filesystem::path& state_dir,
                                            StoreOptions options = {});
  ~SessionStore();
  SessionStore(const SessionStore&) = delete;
  SessionStore& operator=(const SessionStore&) = delete;

  const std::filesystem::path& state_dir() const { return state_dir_; }
  const RecoveryReport& recovery() const { return recovery_; }

  // ---- calibration sets ---------------------------------------------------
  // Checks the free space, then creates an empty set in state `capturing`.
  CalibrationInfo create_calibration(const NewCalibration& request);
  // Stores one image of a set being captured (see write_session_image).
  pipeline::ImageRef write_calibration_image(
      const std::string& id, const ImageSlot& slot, const cv::Mat& image,
      const nlohmann::json& details = nlohmann::json::object());
  // Marks a set complete with the sequencer's checks; every planned image must be stored.
  CalibrationInfo complete_calibration(const std::string& id, const nlohmann::json& checks);
  CalibrationInfo fail_calibration(const std::string& id, const Failure& failure,
                                   const nlohmann::json& checks = nlohmann::json::object());
  // Newest first; unreadable and damaged sets are listed as sessions() lists sessions.
  std::vector<CalibrationInfo> calibrations() const;
  CalibrationInfo calibration(const std::string& id) const;
  // Only a complete set can become current.
  void set_current_calibration(const std::string& id);
  // The current set (state kUnreadable or kDamaged when it is); nothing when
  // none was made current or its folder is gone.
  std::optional<CalibrationInfo> current_calibration() const;

  // ---- sessions -----------------------------------------------------------
  // Checks the free space, then creates the session folder in state
  // `capturing` with the calibration's images linked (or copied) into it.
  SessionInfo create_session(const NewSession& request);
  // Stores one image and records it (sha256, `details` such as captured_at)
  // in session.json. The session must be `capturing`; the image must be 8- or
  // 16-bit greyscale of the session's frame size. An image already stored in
  // that place is never replaced: the same bytes again are accepted (a retry),
  // other bytes are refused with StoreError(ImageExists).
  pipeline::ImageRef write_session_image(const std::string& id, const ImageSlot& slot,
                                         const cv::Mat& image,
                                         const nlohmann::json& details = nlohmann::json::object());
  // What the session still lacks: `resume` captures exactly these.
  MissingImages missing_images(const std::string& id) const;
  // interrupted or failed -> capturing (an image a failure left unrecorded is
  // recorded or moved aside first); returns what is still missing. Every
  // stored image is checked against its sha256 first: StoreError(Damaged)
  // naming each one missing or changed.
  SessionInfo resume_session(const std::string& id);
  // capturing -> complete; every planned image must be stored.
  SessionInfo complete_session(const std::string& id);
  // -> failed, with {code, message} recorded.
  SessionInfo fail_session(const std::string& id, const Failure& failure);
  // capturing -> interrupted (the operator cancelled; resume can finish it).
  SessionInfo interrupt_session(const std::string& id);
  // Newest first. A session whose session.json cannot be read is listed too,
  // state kUnreadable with the reason (last, having no creation time); one
  // whose images are missing or of another size is kDamaged with the reason.
  std::vector<SessionInfo> sessions() const;
  // As listed; throws only for an invalid id (InvalidId) or no such folder (NotFound).
  SessionInfo session(const std::string& id) const;
  pipeline::SessionManifest session_manifest(const std::string& id) const;
  std::filesystem::path session_folder(const std::string& id) const;
  // Where the pipeline writes the session's maps (inside its folder).
  std::filesystem::path maps_folder(const std::string& id) const;
  // Refused while the session is `capturing`; an unreadable session can be deleted.
  void delete_session(const std::string& id);
  // Replaces the session's maps folder whole: `write` fills a hidden staging
  // folder beside it (removed again, whatever `write` throws), which is then
  // renamed into place. Write failures become StoreError (DiskFull, Io).
  void replace_maps(const std::string& id,
                    const std::function<void(const std::filesystem::path& staging,
                                             const DurableWriter& disk)>& write);
  // The writer every file of the state directory goes through (the lamp ledger's too).
  const DurableWriter& disk() const { return disk_; }

  // Bytes a session of `frame` size is estimated to need (its images, the
  // calibration images if they must be copied, the maps, the margin).
  std::uintmax_t estimate_session_bytes(cv::Size frame) const;

 private:
  SessionStore(std::filesystem::path state_dir, StoreOptions options, int lock_fd);

  std::filesystem::path calibrations_dir() const;
  std::filesystem::path sessions_dir() const;
  std::filesystem::path existing_folder(const std::filesystem::path& parent, const std::string& id,
                                        const char* kind) const;
  using Record = std::unique_ptr<store_detail::FolderRecord>;
  using Loader = std::function<Record(const std::filesystem::path&)>;
  // Runs `operation` under the lock, after writing what an earlier full disk
  // left unsaved; a StoreError leaves it with paths relative to the state dir.
  void locked(const std::function<void()>& operation) const;
  std::string relative(const std::string& message) const;
  // The record of `folder`: the one held unsaved, else read from disk.
  Record load_record(const std::filesystem::path& folder, const Loader& load) const;
  Record load_calibration(const std::string& id) const;
  Record load_session(const std::string& id) const;
  // Saves what happened (an image stored, a job's end): held in memory when
  // the disk is full, and rethrown.
  void save_fact(const store_detail::FolderRecord& record) const;
  // Saves a requested change: nothing is held when it fails.
  void save_change(const store_detail::FolderRecord& record) const;
  void write_unsaved() const;
  // Without taking the lock (the caller holds it).
  store_detail::ScannedFolder scan_one(const std::filesystem::path& folder,
                                       const Loader& load) const;
  CalibrationInfo calibration_of(const store_detail::ScannedFolder& folder) const;
  CalibrationInfo calibration_locked(const std::string& id) const;
  SessionInfo session_of(const store_detail::ScannedFolder& folder) const;
  SessionInfo session_locked(const std::string& id) const;
  std::string unique_id(const std::filesystem::path& parent, const std::string& name,
                        std::chrono::system_clock::time_point when) const;
  std::optional<std::string> current_calibration_id() const;
  CalibrationInfo with_current(CalibrationInfo info) const;

  std::filesystem::path state_dir_;
  StoreOptions options_;
  DurableWriter disk_;
  int lock_fd_;
  RecoveryReport recovery_;
  mutable std::mutex mutex_;
  // Guarded by mutex_: records whose manifest could not be written yet, by folder.
  mutable std::map<std::filesystem::path, Record> unsaved_;
};

}  // namespace horizon::daemon
