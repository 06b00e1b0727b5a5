#include "horizon/drivers/hardware_fault.hpp"

namespace horizon::drivers {

const char* fault_code_name(FaultCode code) {
  switch (code) {
    case FaultCode::DeviceNotFound:
      return "device_not_found";
    case FaultCode::DeviceBusy:
      return "device_busy";
    case FaultCode::DeviceGone:
      return "device_gone";
    case FaultCode::ReadBackMismatch:
      return "read_back_mismatch";
    case FaultCode::FrameTimeout:
      return "frame_timeout";
    case FaultCode::FrameDropped:
      return "frame_dropped";
    case FaultCode::Overexposed:
      return "overexposed";
    case FaultCode::DeadLamp:
      return "dead_lamp";
    case FaultCode::Interlock:
      return "interlock_open";
    case FaultCode::LampLimit:
      return "lamp_limit";
    case FaultCode::OnTimeExceeded:
      return "on_time_exceeded";
    case FaultCode::LockedOut:
      return "locked_out";
    case FaultCode::Unsupported:
      return "unsupported";
    case FaultCode::IoError:
      return "io_error";
  }
  return "unknown";
}

}  // namespace horizon::drivers
