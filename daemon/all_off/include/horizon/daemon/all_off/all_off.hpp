#pragma once

// Switching every lamp of a rig off from outside a running daemon: `horizond
// --all-off --config RIG.json` (systemd's ExecStopPost) and the lamp guardian
// (guardian.hpp) both run it once horizond has stopped or died, since relays
// keep their state when the process that switched them is gone (the kernel
// leaves GPIO lines as a dead process left them; a USB board latches).

#include <chrono>
#include <functional>
#include <iosfwd>
#include <memory>
#include <string>

#include "horizon/config/rig_config.hpp"
#include "horizon/drivers/relay_bank.hpp"

namespace horizon::daemon {

// Exit statuses of an all-off.
constexpr int kAllOff = 0;
constexpr int kAllOffDeviceFault = 1;
constexpr int kAllOffBadConfig = 2;

// How long an all-off keeps trying while the relay device is busy. GPIO lines
// and a USB board are exclusive, and the process that held them (a daemon that
// died a moment ago, one still writing its core dump) releases them only once
// the kernel has closed its files.
struct BusyRetry {
  std::chrono::milliseconds up_to{std::chrono::seconds(10)};
  std::chrono::milliseconds every{20};
};

// Opens the rig's relays: drivers::open_relay_bank in horizond, a fake in tests.
using RelayOpener = std::function<std::unique_ptr<drivers::RelayBank>()>;

// Opens the relays with `open` (again every `retry.every` while they are
// busy, for up to `retry.up_to`), switches every channel off through a lamp
// guard, which checks the read-back where the board has one, and says what it
// did on `out`. Returns kAllOff, or kAllOffDeviceFault with the reason on
// `err`, naming the config path.
int switch_every_lamp_off(const config::RigConfig& rig, const std::string& config_path,
                          const RelayOpener& open, std::ostream& out, std::ostream& err,
                          const BusyRetry& retry = {});

// `horizond --all-off`: loads the config (kAllOffBadConfig and the reason on
// `err` when it is invalid), then switch_every_lamp_off with the rig's relays
// alone (never the camera).
int run_all_off(const std::string& config_path, std::ostream& out, std::ostream& err);

}  // namespace horizon::daemon
