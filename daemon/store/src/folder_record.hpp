#pragma once

// One capture folder (a session or a calibration set) as the store handles
// it: its manifest in memory, read from and saved to disk. Sessions and
// calibrations differ only in their manifest; image bookkeeping, recovery and
// state changes are written once against this interface.

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/core/types.hpp>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "horizon/daemon/store/durable_writer.hpp"
#include "horizon/daemon/store/image_slot.hpp"
#include "horizon/daemon/store/records.hpp"
#include "horizon/pipeline/io/session.hpp"

namespace horizon::daemon::store_detail {

class FolderRecord {
 public:
  virtual ~FolderRecord() = default;

  virtual const std::filesystem::path& folder() const = 0;
  // "session 2026-…" / "calibration 2026-…", for messages.
  virtual std::string name() const = 0;
  virtual std::string state() const = 0;
  virtual void set_state(const std::string& state, const std::optional<Failure>& failure) = 0;
  virtual std::optional<Failure> failure() const = 0;
  virtual cv::Size frame_size() const = 0;

  // Every image the folder is meant to hold, in capture order.
  virtual std::vector<ImageSlot> expected_slots() const = 0;
  // The manifest's entry for `slot`, when it has one.
  virtual std::optional<pipeline::ImageRef> recorded(const ImageSlot& slot) const = 0;
  // Records `ref` (and extra keys such as captured_at) in the manifest.
  virtual void record(const ImageSlot& slot, const pipeline::ImageRef& ref,
                      const nlohmann::json& details) = 0;

  // The size the image had when it was stored, when the manifest says
  // (records written before the store kept sizes do not).
  virtual std::optional<std::uintmax_t> recorded_bytes(const ImageSlot& slot) const = 0;

  // Writes the manifest atomically; throws StoreError when it is not valid or
  // cannot be written.
  virtual void save(const DurableWriter& disk) const = 0;
  // A copy, for the store to hold while its manifest cannot be written.
  virtual std::unique_ptr<FolderRecord> clone() const = 0;

  MissingImages missing() const;
  bool expects(const ImageSlot& slot) const;
  // "sessions/ID": the folder relative to the state directory, for messages.
  std::string label() const;
};

using RecordLoader = std::function<std::unique_ptr<FolderRecord>(const std::filesystem::path&)>;

// A folder under sessions/ or calibrations/: its record, or why it has none.
struct ScannedFolder {
  std::string id;
  std::unique_ptr<FolderRecord> record;  // null when unreadable
  std::string problem;                   // why it is unreadable
};

// Every folder under `parent` named by a valid id, in no particular order;
// one whose manifest cannot be read comes with the reason, so a bad folder
// neither hides the others nor is hidden itself.
std::vector<ScannedFolder> scan_folders(const std::filesystem::path& parent,
                                        const RecordLoader& load);

// What is wrong with the images `record` lists: each one missing, or of
// another size than it was stored at, and with `verify_checksums` each one
// whose sha256 differs (reads every image: for resume, not for listings).
std::vector<std::string> image_damage(const FolderRecord& record, bool verify_checksums);
// The problems as one line: "target/N.png is missing; dark.png is 12 bytes, ...".
std::string joined_problems(const std::vector<std::string>& problems);

// Reports `info` (a SessionInfo or CalibrationInfo of `record`) kDamaged, its
// manifest's own state kept as recorded_state, when image_damage finds any.
template <typename Info>
void report_damage(const FolderRecord& record, Info& info) {
  const std::vector<std::string> damage = image_damage(record, false);
  if (damage.empty())
    return;
  info.recorded_state = info.state;
  info.state = kDamaged;
  info.problem = joined_problems(damage);
}

// A folder whose manifest cannot be read: its id, where it is and why.
template <typename Info>
Info unreadable_info(const std::string& id, const std::filesystem::path& folder,
                     const std::string& problem) {
  Info info;
  info.id = id;
  info.state = kUnreadable;
  info.folder = folder;
  info.problem = problem;
  return info;
}

// Newest first, by creation time and then id.
template <typename Info>
void sort_newest_first(std::vector<Info>& infos) {
  std::sort(infos.begin(), infos.end(), [](const Info& a, const Info& b) {
    return std::tie(a.created, a.id) > std::tie(b.created, b.id);
  });
}

// session.json of `folder` (pipeline's SessionManifest, unknown keys kept).
// Throws StoreError(Unreadable) naming the problems.
std::unique_ptr<FolderRecord> load_session_record(const std::filesystem::path& folder);
// A record for a new session; not saved yet.
std::unique_ptr<FolderRecord> new_session_record(const std::filesystem::path& folder,
                                                 pipeline::SessionManifest manifest,
                                                 bool capture_dark, cv::Size frame_size);
// Session-only facts, from a record made by the two functions above; a
// session whose images are damaged (image_damage, without checksums) is
// reported kDamaged with the reason.
SessionInfo session_info(const FolderRecord& record);

// Records which calibration set the session's white references come from.
void set_session_calibration(FolderRecord& record, const nlohmann::json& block);
pipeline::SessionManifest session_manifest(const FolderRecord& record);

// calibration.json of `folder` (format "horizon-calibration/1").
std::unique_ptr<FolderRecord> load_calibration_record(const std::filesystem::path& folder);
std::unique_ptr<FolderRecord> new_calibration_record(const std::filesystem::path& folder,
                                                     const std::string& id,
                                                     const std::string& created,
                                                     const NewCalibration& plan);
CalibrationInfo calibration_info(const FolderRecord& record);

void set_calibration_checks(FolderRecord& record, const nlohmann::json& checks);

inline constexpr const char* kCalibrationManifestFile = "calibration.json";
inline constexpr const char* kCalibrationFormat = "horizon-calibration/1";

}  // namespace horizon::daemon::store_detail
