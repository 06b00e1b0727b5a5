// The store's sessions: creation with the calibration linked in, images,
// state changes, listing and deletion.

#include <algorithm>

#include "folder_record.hpp"
#include "horizon/daemon/store/ids.hpp"
#include "horizon/daemon/store/session_store.hpp"
#include "horizon/daemon/store/store_error.hpp"
#include "record_operations.hpp"
#include "recovery.hpp"
#include "store_files.hpp"

namespace horizon::daemon {
namespace {

namespace fs = std::filesystem;
using namespace store_detail;
using nlohmann::json;

constexpr const char* kCalibrationDarkFile = "calibration/dark.png";

// The calibration must fit the session: complete, taken at the same frame
// size, with a white reference for every lamp and the checkerboard the
// geometry needs.
void check_calibration_fits(const CalibrationInfo& calibration, const NewSession& request) {
  const std::string name = "calibration " + calibration.id;
  auto refuse = [&](const std::string& why) {
    throw StoreError(StoreErrorCode::NoCalibration, name + " " + why + ": calibrate again");
  };
  if (calibration.state == kDamaged)
    refuse("is damaged (" + calibration.problem + ")");
  if (calibration.state != kComplete)
    refuse("is " + calibration.state + ", not complete");
  if (calibration.frame_size != request.frame_size)
    refuse("was taken at " + size_text(calibration.frame_size) + ", but the camera now gives " +
           size_text(request.frame_size));
  for (const auto& lamp : request.manifest.lamps) {
    if (!calibration.white.contains(lamp.name))
      refuse("has no white reference for lamp " + lamp.name);
  }
  if (request.manifest.geometry.checkerboard && !calibration.checkerboard)
    refuse("has no checkerboard image");
}

// Links (or copies) the calibration's images into a session being built.
class CalibrationLinker {
 public:
  CalibrationLinker(const HardLinker& linker, const DurableWriter& disk,
                    const CalibrationInfo& calibration, const fs::path& session)
      : linker_(linker), disk_(disk), calibration_(calibration), session_(session) {}

  pipeline::ImageRef link(const pipeline::ImageRef& ref, const std::string& file) {
    copied_ |=
        link_or_copy(linker_, disk_, calibration_.folder / ref.file, session_ / file, ref.sha256);
    return {file, ref.sha256};
  }
  // Links `ref` as `file` and records it in `slot` of `record`, with its size.
  void link_into(FolderRecord& record, const ImageSlot& slot, const pipeline::ImageRef& ref,
                 const std::string& file) {
    const pipeline::ImageRef linked = link(ref, file);
    record.record(slot, linked, with_size({}, fs::file_size(session_ / file)));
  }
  bool copied() const { return copied_; }

 private:
  const HardLinker& linker_;
  const DurableWriter& disk_;
  const CalibrationInfo& calibration_;
  fs::path session_;
  bool copied_ = false;
};

void link_calibration(CalibrationLinker& linker, const CalibrationInfo& calibration,
                      const NewSession& request, FolderRecord& record) {
  const pipeline::SessionManifest& manifest = request.manifest;
  const bool capture_dark = request.capture_dark;
  for (const auto& lamp : manifest.lamps) {
    const ImageSlot slot = ImageSlot::white(lamp.name);
    linker.link_into(record, slot, calibration.white.at(lamp.name), slot.file());
  }
  if (manifest.geometry.checkerboard) {
    const ImageSlot slot = ImageSlot::checkerboard();
    linker.link_into(record, slot, *calibration.checkerboard, slot.file());
  }
  if (calibration.dark && !capture_dark)
    linker.link_into(record, ImageSlot::dark(), *calibration.dark, kCalibrationDarkFile);
  else if (calibration.dark)
    linker.link(*calibration.dark, kCalibrationDarkFile);
}

json calibration_block(const CalibrationInfo& calibration, bool copied) {
  json block{{"id", calibration.id},
             {"created", calibration.created},
             {"linked_by", copied ? "copy" : "hard-link"}};
  if (calibration.dark)
    block["dark"] = {{"file", kCalibrationDarkFile}, {"sha256", calibration.dark->sha256}};
  return block;
}

}  // namespace

std::uintmax_t SessionStore::estimate_session_bytes(cv::Size frame) const {
  // Eight targets and a dark frame, plus the calibration's eight white
  // references, dark frame and checkerboard in case they must be copied.
  constexpr int kImages = 8 + 1 + 8 + 1 + 1;
  return estimate_bytes(frame, kImages, kMapPlanes, options_.margin);
}

SessionInfo SessionStore::create_session(const NewSession& request) {
  if (request.frame_size.empty())
    throw StoreError(StoreErrorCode::ImageRejected, "a session needs the camera's frame size");
  SessionInfo info;
  locked([&] {
    const auto calibration_id =
        request.calibration_id.empty() ? current_calibration_id() : request.calibration_id;
    if (!calibration_id)
      throw StoreError(StoreErrorCode::NoCalibration,
                       "no calibration set is in use: calibrate the rig first (horizon calibrate)");
    const CalibrationInfo calibration = calibration_info(*load_calibration(*calibration_id));
    check_calibration_fits(calibration, request);
    require_free_space(*options_.free_space, state_dir_, estimate_session_bytes(request.frame_size),
                       "a session");
    const auto now = options_.clock();
    const std::string id = unique_id(sessions_dir(), request.name, now);
    build_folder(sessions_dir(), id, [&](const fs::path& staging) {
      pipeline::SessionManifest manifest = request.manifest;
      manifest.id = id;
      manifest.created = iso_utc(now);
      manifest.state = kCapturing;
      auto record = new_session_record(staging, manifest, request.capture_dark, request.frame_size);
      CalibrationLinker linker(*options_.hard_linker, disk_, calibration, staging);
      link_calibration(linker, calibration, request, *record);
      set_session_calibration(*record, calibration_block(calibration, linker.copied()));
      record->save(disk_);
    });
    info = session_info(*load_session(id));
  });
  return info;
}

pipeline::ImageRef SessionStore::write_session_image(const std::string& id, const ImageSlot& slot,
                                                     const cv::Mat& image, const json& details) {
  require_valid_id(id, "session");
  const Bytes png = image.empty() ? Bytes{} : encode_png(image);  // outside the lock: slow
  pipeline::ImageRef ref;
  locked([&] {
    auto record = load_session(id);
    check_image(*record, slot, image);
    if (store_image(disk_, *record, slot, png, details))
      save_fact(*record);
    ref = *record->recorded(slot);
  });
  return ref;
}

MissingImages SessionStore::missing_images(const std::string& id) const {
  MissingImages missing;
  locked([&] { missing = load_session(id)->missing(); });
  return missing;
}

SessionInfo SessionStore::resume_session(const std::string& id) {
  SessionInfo info;
  locked([&] {
    auto record = load_session(id);
    if (record->state() != kInterrupted && record->state() != kFailed)
      throw StoreError(StoreErrorCode::WrongState,
                       "cannot resume " + record->name() + ": it is " + record->state() +
                           " (only interrupted or failed sessions resume)");
    const std::vector<std::string> damage = image_damage(*record, true);
    if (!damage.empty())
      throw StoreError(StoreErrorCode::Damaged,
                       "cannot resume " + record->name() + ": it is damaged (" +
                           joined_problems(damage) +
                           "); restore the files from a backup, or delete the session and "
                           "capture it again");
    // A failure can fall between an image's rename and its manifest update too.
    RecoveryReport ignored;
    adopt_unrecorded_images(*record, record->label(), ignored);
    record->set_state(kCapturing, std::nullopt);
    save_change(*record);
    info = session_info(*record);
  });
  return info;
}

SessionInfo SessionStore::complete_session(const std::string& id) {
  SessionInfo info;
  locked([&] {
    auto record = load_session(id);
    complete(*record);
    save_change(*record);
    info = session_info(*record);
  });
  return info;
}

SessionInfo SessionStore::fail_session(const std::string& id, const Failure& failure) {
  SessionInfo info;
  locked([&] {
    auto record = load_session(id);
    record->set_state(kFailed, failure);
    save_fact(*record);
    info = session_info(*record);
  });
  return info;
}

SessionInfo SessionStore::interrupt_session(const std::string& id) {
  SessionInfo info;
  locked([&] {
    auto record = load_session(id);
    require_state(*record, kCapturing, "interrupt");
    record->set_state(kInterrupted, std::nullopt);
    save_fact(*record);
    info = session_info(*record);
  });
  return info;
}

SessionInfo SessionStore::session_of(const ScannedFolder& folder) const {
  if (!folder.record)
    return unreadable_info<SessionInfo>(folder.id, sessions_dir() / folder.id,
                                        relative(folder.problem));
  return session_info(*folder.record);
}

std::vector<SessionInfo> SessionStore::sessions() const {
  std::vector<SessionInfo> found;
  locked([&] {
    const Loader load = [this](const fs::path& folder) {
      return load_record(folder, &load_session_record);
    };
    for (const ScannedFolder& folder : scan_folders(sessions_dir(), load))
      found.push_back(session_of(folder));
    sort_newest_first(found);
  });
  return found;
}

SessionInfo SessionStore::session_locked(const std::string& id) const {
  const fs::path folder = existing_folder(sessions_dir(), id, "session");
  return session_of(scan_one(folder, &load_session_record));
}

SessionInfo SessionStore::session(const std::string& id) const {
  SessionInfo info;
  locked([&] { info = session_locked(id); });
  return info;
}

pipeline::SessionManifest SessionStore::session_manifest(const std::string& id) const {
  pipeline::SessionManifest manifest;
  locked([&] { manifest = store_detail::session_manifest(*load_session(id)); });
  return manifest;
}

fs::path SessionStore::session_folder(const std::string& id) const {
  fs::path folder;
  locked([&] { folder = existing_folder(sessions_dir(), id, "session"); });
  return folder;
}

fs::path SessionStore::maps_folder(const std::string& id) const {
  return session_folder(id) / kMapsFolder;
}

void SessionStore::delete_session(const std::string& id) {
  locked([&] {
    const fs::path folder = existing_folder(sessions_dir(), id, "session");
    const SessionInfo info = session_locked(id);
    if (info.state == kCapturing)
      throw StoreError(
          StoreErrorCode::WrongState,
          "cannot delete session " + id + " while it is being captured: cancel the capture first");
    // Renamed first, so that a crash half-way through the removal leaves a
    // hidden folder recovery finishes removing, not a half-deleted session.
    const fs::path doomed = sessions_dir() / (std::string(kDeletingPrefix) + id);
    rename_durably(folder, doomed);
    unsaved_.erase(folder);
    fs::remove_all(doomed);
    sync_directory(sessions_dir());
  });
}

void SessionStore::replace_maps(
    const std::string& id,
    const std::function<void(const fs::path& staging, const DurableWriter& disk)>& write) {
  const fs::path maps = maps_folder(id);
  // Not under the lock: encoding the maps takes seconds at 12 MP, and nothing
  // else touches the maps of a session being captured (it cannot be deleted).
  try {
    disk_.run("the maps of session " + id, 0, [&] {
      replace_folder(maps, [&](const fs::path& staging) { write(staging, disk_); });
    });
  } catch (const StoreError& error) {
    throw StoreError(error.code(), relative(error.what()));
  }
}

}  // namespace horizon::daemon
