#pragma once

// What goes wrong in the session store, with a stable code for the API and a
// sentence the technician can act on.

#include <chrono>
#include <stdexcept>
#include <string>
#include <string_view>

namespace horizon::daemon {

enum class StoreErrorCode {
  InvalidId,        // not a usable session or calibration id (path traversal, bad characters)
  NotFound,         // no such session or calibration
  AlreadyExists,    // a session or calibration of that id exists already
  WrongState,       // e.g. writing into a complete session, deleting one being captured
  ImageExists,      // a different image is already stored in that place
  ImageRejected,    // wrong size, bit depth or lamp name
  Incomplete,       // completing a session or calibration that lacks images
  NoCalibration,    // no calibration set to link into a new session
  DiskFull,         // not enough free space for what is about to be captured
  Unreadable,       // a manifest on disk cannot be read
  Damaged,          // a stored image is missing or no longer holds the bytes its manifest records
  InvalidManifest,  // what would be written is not a valid manifest (a caller's mistake)
  StateDirBusy,     // another horizond uses the state directory
  Io,               // the file system refused (permissions, I/O error)
};

// "invalid_id", "not_found", ...: stable, used by the API's error bodies.
std::string_view code_name(StoreErrorCode code);

class StoreError : public std::runtime_error {
 public:
  StoreError(StoreErrorCode code, const std::string& message,
             std::chrono::steady_clock::time_point when = std::chrono::steady_clock::now())
      : std::runtime_error(message), code_(code), when_(when) {}
  StoreErrorCode code() const { return code_; }
  // When the file system refused (not when a caller caught it): of two writes failing
  // on a full disk in two threads, the one that failed first is the cause.
  std::chrono::steady_clock::time_point when() const { return when_; }

 private:
  StoreErrorCode code_;
  std::chrono::steady_clock::time_point when_;
};

}  // namespace horizon::daemon
