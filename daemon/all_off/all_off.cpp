#include "all_off.hpp"

#include <ostream>

#include "horizon/config/load.hpp"
#include "horizon/drivers/lamp_guard.hpp"
#include "horizon/drivers/registry.hpp"

namespace horizon::daemon {

namespace {

constexpr int kAllOff = 0;
constexpr int kDeviceFault = 1;
constexpr int kBadConfig = 2;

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

}  // namespace

int run_all_off(const std::string& config_path, std::ostream& out, std::ostream& err) {
  config::RigConfig rig;
  try {
    rig = config::load_rig_config(config_path);
  } catch (const config::ConfigError& error) {
    err << error.what() << "\n";
    return kBadConfig;
  }
  try {
    // No interlock: switching off is safe whatever the door does.
    drivers::LampGuard guard(drivers::open_relay_bank(rig, config_path),
                             drivers::lamp_guard_settings(rig));
    if (!say_what_was_done(guard, rig, config_path, out)) {
      err << "horizond: a relay still reads on after all-off: switch the lamps' mains supply off\n";
      return kDeviceFault;
    }
  } catch (const drivers::StartupError& error) {
    err << "horizond: cannot switch the lamps off: " << error.what() << "\n";
    return kDeviceFault;
  } catch (const drivers::HardwareFault& fault) {
    err << "horizond: cannot switch the lamps off: " << config_path << ": " << fault.what() << "\n";
    return kDeviceFault;
  }
  return kAllOff;
}

}  // namespace horizon::daemon
