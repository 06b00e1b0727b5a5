#pragma once

// The safety layer every relay backend runs under (DESIGN.md): all lamps off at
// start and stop, never more lamps on than allowed, a maximum on-time per lamp
// enforced by the guard's own timer thread even when the caller hangs, no lamp
// on while the interlock is open, and every switch logged with a timestamp.

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "horizon/config/rig_config.hpp"
#include "horizon/drivers/hardware_fault.hpp"
#include "horizon/drivers/operator_input.hpp"
#include "horizon/drivers/relay_bank.hpp"

namespace horizon::drivers {

// true: closed (safe to light lamps); false: open; nullopt: no interlock fitted.
// It may throw; the guard then treats the interlock as open.
using InterlockSource = std::function<std::optional<bool>()>;

// Called from the guard's timer thread when it switched everything off on its
// own (on-time limit, interlock opened), so the daemon can report it at once.
using GuardFaultCallback = std::function<void(const HardwareFault&)>;

struct LampGuardSettings {
  int max_lamps_on = 1;
  std::chrono::milliseconds max_on_time{15000};
  // How often the timer thread reads the interlock while a lamp is on.
  std::chrono::milliseconds interlock_poll{20};
  // Lamp name of each relay channel, for messages; "" (or absent): no lamp.
  std::vector<std::string> lamp_of_channel;
};

// The rig's limits (timing.max_lamps_on, timing.max_lamp_on_ms) and lamp names.
LampGuardSettings lamp_guard_settings(const config::RigConfig& rig);

// Reads the interlock of an operator input; an empty source when there is none.
InterlockSource interlock_of(OperatorInput* input);

// One switch the guard commanded, as it commanded it.
struct LampSwitchRecord {
  std::chrono::steady_clock::time_point steady;
  std::chrono::system_clock::time_point system;
  int channel = 0;
  std::string lamp;  // "" when no lamp is wired to the channel
  bool on = false;
  // "requested", "start-up", "shutdown", "on-time limit", "interlock opened",
  // "switching failed" (the all-off after a bank fault), "locked out".
  std::string reason;
};

class LampGuard {
 public:
  // Switches every channel off (and checks the read-back where the bank has
  // one) before returning; throws HardwareFault when it cannot.
  LampGuard(std::unique_ptr<RelayBank> bank, LampGuardSettings settings,
            InterlockSource interlock = {}, GuardFaultCallback on_fault = {});
  // Switches every channel off; never throws (a failure is logged).
  ~LampGuard();

  LampGuard(const LampGuard&) = delete;
  LampGuard& operator=(const LampGuard&) = delete;

  // Each call first throws the fault the timer thread recorded since the last
  // call (OnTimeExceeded, Interlock), once. switch_on refuses with LampLimit
  // when max_lamps_on lamps are on, and with Interlock while it is open. A bank
  // fault while switching makes the guard switch everything off, then rethrow.
  void switch_on(int channel);
  void switch_off(int channel);
  // Switches every channel off, then throws the recorded fault if there is one.
  void all_off();
  // Throws the recorded fault if there is one.
  void check();
  // Locks every lamp out for the rest of the guard's life, for a safety
  // condition it cannot see itself (horizond: its lamp guardian died): every
  // lamp off at once, and switch_on refuses with LockedOut and `reason`. A lamp
  // that was on also records a LockedOut fault, which the next call throws, so
  // the job that lit it ends. The first reason stays.
  void lock_out(const std::string& reason);
  // The lock-out's reason, when there is one.
  std::optional<std::string> locked_out() const;

  std::vector<int> channels_on() const;
  std::optional<HardwareFault> pending_fault() const;
  std::vector<LampSwitchRecord> switch_log() const;
  int channel_count() const { return channel_count_; }
  // "lamp NE (channel 1)", or "channel 5" for a channel without a lamp.
  std::string name_of(int channel) const;
  std::string describe_bank() const;
  // The bank's read-back, where the hardware can report one.
  std::optional<std::vector<bool>> read_back();

 private:
  using Clock = std::chrono::steady_clock;
  using Lock = std::unique_lock<std::mutex>;

  void check_channel(int channel) const;
  void throw_pending_fault();
  std::optional<std::string> interlock_open_reason() const;
  void refuse_if_interlock_open(int channel, const std::optional<std::string>& open) const;
  void refuse_if_at_limit(int channel) const;
  int count_on() const;
  std::string names_on() const;  // "lamp N (channel 0) is", "..., ... are"
  void switch_bank(int channel, bool on, const char* reason);
  void switch_all_off(const char* reason);
  void emergency_all_off() noexcept;
  void verify_all_off();
  bool reads_on(int channel);  // per the bank's read-back; false when it has none
  void replan();               // wakes the timer to recompute its next deadline
  void record(int channel, bool on, const char* reason);

  void run_timer(std::stop_token stop);
  void enforce_on_time(Clock::time_point now, std::vector<HardwareFault>& tripped);
  void enforce_interlock(Lock& lock, std::vector<HardwareFault>& tripped);
  void retry_failed_all_off();
  HardwareFault trip(FaultCode code, std::string message, const char* reason);
  void report(const std::vector<HardwareFault>& tripped) const;
  Clock::time_point next_wake(Clock::time_point now) const;

  std::unique_ptr<RelayBank> bank_;
  LampGuardSettings settings_;
  InterlockSource interlock_;
  GuardFaultCallback on_fault_;
  int channel_count_ = 0;

  mutable std::mutex mutex_;  // guards everything below and every bank call
  std::condition_variable_any wake_;
  std::vector<std::optional<Clock::time_point>> on_since_;  // per channel
  std::optional<HardwareFault> fault_;
  std::vector<LampSwitchRecord> log_;
  std::uint64_t changes_ = 0;                       // bumped by every switch, so the timer re-plans
  std::optional<Clock::time_point> retry_all_off_;  // a timer all-off that failed
  std::optional<std::string> locked_out_;           // lock_out's reason
  std::jthread timer_;                              // last: it starts once everything above exists
};

}  // namespace horizon::drivers
