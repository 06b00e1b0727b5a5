#pragma once

#include <stdexcept>
#include <string>

namespace horizon::drivers {

// Stable codes for faults of the physical world; the daemon's API reports them.
enum class FaultCode {
  DeviceNotFound,
  DeviceBusy,
  DeviceGone,
  ReadBackMismatch,
  FrameTimeout,
  FrameDropped,
  Overexposed,
  DeadLamp,
  Interlock,
  LampLimit,
  OnTimeExceeded,
  LockedOut,  // LampGuard::lock_out: a safety condition outside the guard failed
  Unsupported,
  IoError,
};

const char* fault_code_name(FaultCode code);  // e.g. "frame_timeout"

// A recoverable fault with a sentence a technician can act on.
class HardwareFault : public std::runtime_error {
 public:
  HardwareFault(FaultCode code, const std::string& message)
      : std::runtime_error(message), code_(code) {}
  FaultCode code() const { return code_; }

 private:
  FaultCode code_;
};

}  // namespace horizon::drivers
