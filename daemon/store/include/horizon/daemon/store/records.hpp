#pragma once

// What the store says about a calibration set or a session, and what it is
// asked to create.

#include <chrono>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/core/types.hpp>
#include <optional>
#include <string>
#include <vector>

#include "horizon/daemon/store/image_slot.hpp"
#include "horizon/pipeline/io/session.hpp"

namespace horizon::daemon {

// The states of session.json (and of calibration.json, which uses the same four).
inline constexpr const char* kCapturing = "capturing";
inline constexpr const char* kInterrupted = "interrupted";
inline constexpr const char* kComplete = "complete";
inline constexpr const char* kFailed = "failed";
// Two more that the store reports (in SessionInfo and CalibrationInfo) but
// never writes: the folder's manifest cannot be read, or an image it lists is
// missing or changed. Nothing is repaired or removed behind the user's back:
// the reason says what is wrong; deleting the folder is the user's decision.
inline constexpr const char* kUnreadable = "unreadable";
inline constexpr const char* kDamaged = "damaged";

// Why a capture failed, as recorded under "failure" ({code, message}).
struct Failure {
  std::string code;     // stable, e.g. "camera_timeout", "lamp_not_lighting"
  std::string message;  // for the technician

  bool operator==(const Failure&) const = default;
};

struct NewCalibration {
  std::string name;  // id suffix (may be empty): the id is <UTC time>[-name]
  std::vector<std::string> lamps = {"N", "NE", "E", "SE", "S", "SW", "W", "NW"};
  bool dark = true;          // a dark frame belongs to the set
  bool checkerboard = true;  // a checkerboard image belongs to the set
  cv::Size frame_size;       // of every image
  // Anything else worth keeping with the set (camera settings, board geometry);
  // stored as "details" in calibration.json.
  nlohmann::json details = nlohmann::json::object();
};

struct CalibrationInfo {
  std::string id;
  std::string created;  // ISO 8601 UTC
  std::chrono::system_clock::time_point created_time;
  std::string state;  // as recorded, or kUnreadable / kDamaged
  std::optional<Failure> failure;
  // Why the set is unreadable or damaged (files relative to the state directory).
  std::string problem;
  std::string recorded_state;  // calibration.json's own state when damaged
  bool current = false;        // the set new sessions use
  cv::Size frame_size;
  std::vector<std::string> lamps;
  std::map<std::string, pipeline::ImageRef> white;
  std::optional<pipeline::ImageRef> dark;
  std::optional<pipeline::ImageRef> checkerboard;
  nlohmann::json checks = nlohmann::json::object();   // what the sequencer verified
  nlohmann::json details = nlohmann::json::object();  // NewCalibration::details
  MissingImages missing;
  std::filesystem::path folder;

  // For the status route's calibration age and its warning past a configured age.
  std::chrono::seconds age(std::chrono::system_clock::time_point now) const;
};

struct NewSession {
  std::string name;  // id suffix, e.g. "small-objects": the id is <UTC time>-<name>
  // Lamps, camera and geometry as session.json will hold them. The store sets
  // id, created, state and every image entry (and checkerboard.image/sha256).
  pipeline::SessionManifest manifest;
  // true: the session captures its own dark.png; false: the calibration's dark
  // frame is used as images.dark.
  bool capture_dark = true;
  cv::Size frame_size;         // of every image
  std::string calibration_id;  // empty: the current calibration
};

struct SessionInfo {
  std::string id;
  std::string created;  // empty when unreadable
  std::string state;    // session.json's, or kUnreadable / kDamaged
  std::optional<Failure> failure;
  std::string calibration_id;
  MissingImages missing;  // what `resume` still has to capture
  std::filesystem::path folder;
  // Why the session is unreadable ("sessions/ID/session.json cannot be read:
  // ...") or damaged ("target/N.png is missing"); empty otherwise.
  std::string problem;
  std::string recorded_state;  // session.json's own state when damaged
};

// What opening the store found and repaired after a crash, power loss or kill -9.
struct RecoveryReport {
  std::vector<std::string>
      interrupted;  // "session ID" / "calibration ID": capturing -> interrupted
  std::vector<std::string>
      recorded_images;  // "sessions/ID/target/E.png": on disk, now in the manifest
  std::vector<std::string> orphaned_images;    // "sessions/ID/target/E.png -> …orphan (why)"
  std::vector<std::string> removed_temporary;  // leftovers of atomic writes and staging folders
  std::vector<std::string> unreadable;         // "sessions/ID: why"; left exactly as found
  // "session ID: why": changed in memory, but its manifest cannot be written
  // yet (a full disk); the store writes it as soon as a write succeeds.
  std::vector<std::string> unsaved;

  bool empty() const;
  // One sentence per finding, for the log.
  std::vector<std::string> lines() const;
};

}  // namespace horizon::daemon
