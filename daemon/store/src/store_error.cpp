#include "horizon/daemon/store/store_error.hpp"

namespace horizon::daemon {

std::string_view code_name(StoreErrorCode code) {
  switch (code) {
    case StoreErrorCode::InvalidId:
      return "invalid_id";
    case StoreErrorCode::NotFound:
      return "not_found";
    case StoreErrorCode::AlreadyExists:
      return "already_exists";
    case StoreErrorCode::WrongState:
      return "wrong_state";
    case StoreErrorCode::ImageExists:
      return "image_exists";
    case StoreErrorCode::ImageRejected:
      return "image_rejected";
    case StoreErrorCode::Incomplete:
      return "incomplete";
    case StoreErrorCode::NoCalibration:
      return "no_calibration";
    case StoreErrorCode::DiskFull:
      return "disk_full";
    case StoreErrorCode::Unreadable:
      return "unreadable";
    case StoreErrorCode::Damaged:
      return "damaged";
    case StoreErrorCode::InvalidManifest:
      return "invalid_manifest";
    case StoreErrorCode::StateDirBusy:
      return "state_dir_busy";
    case StoreErrorCode::Io:
      return "io_error";
  }
  return "unknown";
}

}  // namespace horizon::daemon
