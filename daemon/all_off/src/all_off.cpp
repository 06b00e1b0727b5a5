#include "horizon/daemon/all_off/all_off.hpp"

#include <optional>
#include <ostream>
#include <thread>

#include "horizon/config/load.hpp"
#include "horizon/drivers/lamp_guard.hpp"
#include "horizon/drivers/registry.hpp"

namespace horizon::daemon {

namespace {

using Clock = std::chrono::steady_clock;

// Prints each lamp's state; false when the board still reads one on.
bool say_what_was_done(drivers::LampGuard& guard, const config::RigConfig& rig,
                       const std::string& config_path, std::ostream& out) {
  out << "horizond: every relay channel switched off on " << guard.describe_bank() << " (rig \""
      << rig.name << "\", " << config_path << ")\n";
  const std::optional<std::vector<bool>> state = guard.read_back();
  bool all_read_off = true;
  for (const config::Lamp& lamp : rig.lamps) {
    const auto channel = static_cast<std::size_t>(lamp.relay_channel);
    const char* read_back = !state               ? ""
                            : state->at(channel) ? ", but the board reads it ON"
                                                 : ", read back off";
    out << "  " << guard.name_of(lamp.relay_channel) << ": off" << read_back << "\n";
    all_read_off = all_read_off && !(state && state->at(channel));
  }
  if (!state) {
    out << "  (this relay board cannot report its contacts: check that the lamps are dark)\n";
  }
  return all_read_off;
}

// The device's busy fault, whichever layer reported it (the registry wraps the
// backend's HardwareFault into a StartupError naming the JSON path).
bool is_busy(const std::exception& error) {
  if (const auto* startup = dynamic_cast<const drivers::StartupError*>(&error)) {
    return startup->code() == drivers::FaultCode::DeviceBusy;
  }
  const auto* fault = dynamic_cast<const drivers::HardwareFault*>(&error);
  return fault != nullptr && fault->code() == drivers::FaultCode::DeviceBusy;
}

std::unique_ptr<drivers::RelayBank> open_once_free(const RelayOpener& open, const BusyRetry& retry,
                                                   std::ostream& err) {
  const Clock::time_point deadline = Clock::now() + retry.up_to;
  bool said_busy = false;
  for (;;) {
    try {
      return open();
    } catch (const std::exception& error) {
      if (!is_busy(error) || Clock::now() >= deadline) {
        throw;
      }
      if (!said_busy) {
        err << "horizond: the relays are busy (" << error.what() << "): trying again for up to "
            << std::chrono::duration_cast<std::chrono::seconds>(retry.up_to).count() << " s\n";
        said_busy = true;
      }
    }
    std::this_thread::sleep_for(retry.every);
  }
}

}  // namespace

int switch_every_lamp_off(const config::RigConfig& rig, const std::string& config_path,
                          const RelayOpener& open, std::ostream& out, std::ostream& err,
                          const BusyRetry& retry) {
  try {
    // No interlock: switching off is safe whatever the door does.
    drivers::LampGuard guard(open_once_free(open, retry, err), drivers::lamp_guard_settings(rig));
    if (!say_what_was_done(guard, rig, config_path, out)) {
      err << "horizond: a relay still reads on after all-off: switch the lamps' mains supply off\n";
      return kAllOffDeviceFault;
    }
  } catch (const drivers::StartupError& error) {
    err << "horizond: cannot switch the lamps off: " << error.what() << "\n";
    return kAllOffDeviceFault;
  } catch (const drivers::HardwareFault& fault) {
    err << "horizond: cannot switch the lamps off: " << config_path << ": " << fault.what() << "\n";
    return kAllOffDeviceFault;
  }
  return kAllOff;
}

int run_all_off(const std::string& config_path, std::ostream& out, std::ostream& err) {
  config::RigConfig rig;
  try {
    rig = config::load_rig_config(config_path);
  } catch (const config::ConfigError& error) {
    err << error.what() << "\n";
    return kAllOffBadConfig;
  }
  return switch_every_lamp_off(
      rig, config_path, [&] { return drivers::open_relay_bank(rig, config_path); }, out, err);
}

}  // namespace horizon::daemon
