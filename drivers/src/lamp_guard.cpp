#include "horizon/drivers/lamp_guard.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <stdexcept>

namespace horizon::drivers {

namespace {

// A bank that failed to switch off is tried again this often while the guard
// believes a lamp is on: there is nothing else left to do for it.
constexpr std::chrono::milliseconds kRetryPeriod{1000};
// With nothing to watch the timer still wakes now and then; any change wakes it.
constexpr std::chrono::hours kIdleWake{1};

long long ms_since(std::chrono::steady_clock::time_point since,
                   std::chrono::steady_clock::time_point now) {
  return std::chrono::duration_cast<std::chrono::milliseconds>(now - since).count();
}

std::string lamps_word(int count) {
  return std::to_string(count) + (count == 1 ? " lamp" : " lamps");
}

}  // namespace

LampGuardSettings lamp_guard_settings(const config::RigConfig& rig) {
  LampGuardSettings settings;
  settings.max_lamps_on = rig.timing.max_lamps_on;
  settings.max_on_time = std::chrono::milliseconds(rig.timing.max_lamp_on_ms);
  const int channels = config::relay_channel_count(rig.relays);
  settings.lamp_of_channel.assign(static_cast<std::size_t>(std::max(channels, 0)), "");
  for (const config::Lamp& lamp : rig.lamps) {
    if (lamp.relay_channel >= 0 && lamp.relay_channel < channels) {
      settings.lamp_of_channel[static_cast<std::size_t>(lamp.relay_channel)] = lamp.name;
    }
  }
  return settings;
}

InterlockSource interlock_of(OperatorInput* input) {
  if (input == nullptr) {
    return {};
  }
  return [input] { return input->interlock_closed(); };
}

LampGuard::LampGuard(std::unique_ptr<RelayBank> bank, LampGuardSettings settings,
                     InterlockSource interlock, GuardFaultCallback on_fault)
    : bank_(std::move(bank)),
      settings_(std::move(settings)),
      interlock_(std::move(interlock)),
      on_fault_(std::move(on_fault)) {
  if (!bank_) {
    throw std::invalid_argument("the lamp guard needs a relay bank");
  }
  if (settings_.max_lamps_on < 1 || settings_.max_on_time.count() <= 0 ||
      settings_.interlock_poll.count() <= 0) {
    throw std::invalid_argument("lamp guard limits must be positive");
  }
  channel_count_ = bank_->channel_count();
  on_since_.assign(static_cast<std::size_t>(channel_count_), std::nullopt);
  {
    // A killed predecessor may have left lamps on: nothing starts before they are off.
    const Lock lock(mutex_);
    switch_all_off("start-up");
    verify_all_off();
  }
  timer_ = std::jthread([this](std::stop_token stop) { run_timer(stop); });
}

LampGuard::~LampGuard() {
  timer_.request_stop();
  if (timer_.joinable()) {
    timer_.join();
  }
  try {
    const Lock lock(mutex_);
    switch_all_off("shutdown");
  } catch (const std::exception& error) {
    spdlog::critical(
        "the lamp guard could not switch the lamps off at shutdown: {}; switch the "
        "lamps' mains supply off",
        error.what());
  } catch (...) {
    spdlog::critical("the lamp guard could not switch the lamps off at shutdown");
  }
}

// ---- the caller's side ------------------------------------------------------

void LampGuard::switch_on(int channel) {
  check_channel(channel);
  // Read without the lock: a slow interlock input must not stall the timer.
  const std::optional<std::string> open = interlock_open_reason();
  const Lock lock(mutex_);
  throw_pending_fault();
  if (retry_all_off_) {
    throw HardwareFault(FaultCode::IoError,
                        "cannot switch on " + name_of(channel) +
                            ": the relays failed to switch off earlier and the guard is still "
                            "retrying; check the relay board and its cable");
  }
  if (locked_out_) {
    throw HardwareFault(FaultCode::LockedOut,
                        "cannot switch on " + name_of(channel) + ": " + *locked_out_);
  }
  refuse_if_interlock_open(channel, open);
  if (on_since_[static_cast<std::size_t>(channel)]) {
    return;  // already on: its on-time keeps counting from when it went on
  }
  refuse_if_at_limit(channel);
  // The on-time counts from before the command: a slow bank only makes it safer.
  on_since_[static_cast<std::size_t>(channel)] = Clock::now();
  switch_bank(channel, true, "requested");
}

void LampGuard::switch_off(int channel) {
  check_channel(channel);
  const Lock lock(mutex_);
  throw_pending_fault();
  auto& since = on_since_[static_cast<std::size_t>(channel)];
  const std::optional<Clock::time_point> was_on_since = since;
  switch_bank(channel, false, "requested");
  since.reset();
  if (reads_on(channel)) {
    emergency_all_off();
    // Still lit: it keeps counting against the limits and its deadline.
    since = was_on_since.value_or(Clock::now());
    throw HardwareFault(FaultCode::ReadBackMismatch,
                        name_of(channel) +
                            " still reads on after it was switched off: its relay may be stuck "
                            "or welded; switch the lamps' mains supply off and check the relay "
                            "board");
  }
}

void LampGuard::all_off() {
  const Lock lock(mutex_);
  switch_all_off("requested");
  throw_pending_fault();
}

void LampGuard::check() {
  const Lock lock(mutex_);
  throw_pending_fault();
}

void LampGuard::lock_out(const std::string& reason) {
  const Lock lock(mutex_);
  if (!locked_out_) {
    locked_out_ = reason;
  }
  if (count_on() > 0) {
    trip(FaultCode::LockedOut,
         reason + " while " + names_on() + " on: the lamp guard switched every lamp off",
         "locked out");
    return;
  }
  try {
    switch_all_off("locked out");  // for a lamp the guard does not know of
  } catch (const std::exception&) {
    // Logged by switch_all_off; no lamp is on as far as the guard knows.
  }
}

std::optional<std::string> LampGuard::locked_out() const {
  const Lock lock(mutex_);
  return locked_out_;
}

std::vector<int> LampGuard::channels_on() const {
  const Lock lock(mutex_);
  std::vector<int> on;
  for (int channel = 0; channel < channel_count_; ++channel) {
    if (on_since_[static_cast<std::size_t>(channel)]) {
      on.push_back(channel);
    }
  }
  return on;
}

std::optional<HardwareFault> LampGuard::pending_fault() const {
  const Lock lock(mutex_);
  return fault_;
}

std::vector<LampSwitchRecord> LampGuard::switch_log() const {
  const Lock lock(mutex_);
  return log_;
}

std::string LampGuard::name_of(int channel) const {
  const auto index = static_cast<std::size_t>(channel);
  if (channel >= 0 && index < settings_.lamp_of_channel.size() &&
      !settings_.lamp_of_channel[index].empty()) {
    return "lamp " + settings_.lamp_of_channel[index] + " (channel " + std::to_string(channel) +
           ")";
  }
  return "channel " + std::to_string(channel);
}

std::string LampGuard::describe_bank() const {
  const Lock lock(mutex_);
  return bank_->describe();
}

std::optional<std::vector<bool>> LampGuard::read_back() {
  const Lock lock(mutex_);
  return bank_->read_back();
}

// ---- checks and switching (the lock is held) -------------------------------

void LampGuard::check_channel(int channel) const {
  if (channel < 0 || channel >= channel_count_) {
    throw std::out_of_range("relay channel " + std::to_string(channel) + " out of range (0.." +
                            std::to_string(channel_count_ - 1) + ")");
  }
}

void LampGuard::throw_pending_fault() {
  if (fault_) {
    const HardwareFault fault = *fault_;
    fault_.reset();
    throw fault;
  }
}

std::optional<std::string> LampGuard::interlock_open_reason() const {
  if (!interlock_) {
    return std::nullopt;
  }
  try {
    const std::optional<bool> closed = interlock_();
    if (!closed.has_value() || *closed) {
      return std::nullopt;
    }
    return std::string("the interlock is open");
  } catch (const std::exception& error) {
    // An interlock that cannot be read is treated as open: it fails safe.
    return std::string("the interlock cannot be read (") + error.what() + ")";
  }
}

void LampGuard::refuse_if_interlock_open(int channel,
                                         const std::optional<std::string>& open) const {
  if (open) {
    throw HardwareFault(FaultCode::Interlock, "cannot switch on " + name_of(channel) + ": " +
                                                  *open + "; close the door (interlock) first");
  }
}

void LampGuard::refuse_if_at_limit(int channel) const {
  if (count_on() < settings_.max_lamps_on) {
    return;
  }
  throw HardwareFault(FaultCode::LampLimit,
                      "cannot switch on " + name_of(channel) + ": " + names_on() +
                          " already on and at most " + lamps_word(settings_.max_lamps_on) +
                          " may be on at once (timing.max_lamps_on); switch one off first");
}

int LampGuard::count_on() const {
  return static_cast<int>(std::count_if(on_since_.begin(), on_since_.end(),
                                        [](const auto& since) { return since.has_value(); }));
}

std::string LampGuard::names_on() const {
  std::string names;
  for (int channel = 0; channel < channel_count_; ++channel) {
    if (on_since_[static_cast<std::size_t>(channel)]) {
      names += (names.empty() ? "" : ", ") + name_of(channel);
    }
  }
  return names.empty() ? "no lamp" : names + (count_on() == 1 ? " is" : " are");
}

void LampGuard::switch_bank(int channel, bool on, const char* reason) {
  try {
    bank_->set(channel, on);
  } catch (...) {
    emergency_all_off();
    throw;
  }
  record(channel, on, reason);
  spdlog::info("{} {} ({})", name_of(channel), on ? "on" : "off", reason);
}

void LampGuard::switch_all_off(const char* reason) {
  try {
    bank_->all_off();
  } catch (const std::exception& error) {
    spdlog::error("switching all lamps off ({}) failed: {}", reason, error.what());
    if (count_on() > 0) {
      retry_all_off_ = Clock::now() + kRetryPeriod;
      replan();
    }
    throw;
  }
  retry_all_off_.reset();
  for (int channel = 0; channel < channel_count_; ++channel) {
    on_since_[static_cast<std::size_t>(channel)].reset();
    record(channel, false, reason);
  }
  spdlog::info("all lamps off ({})", reason);
}

void LampGuard::emergency_all_off() noexcept {
  try {
    switch_all_off("switching failed");
  } catch (const std::exception& error) {
    spdlog::critical(
        "after a relay fault the lamps could not be switched off ({}); switch the "
        "lamps' mains supply off",
        error.what());
  } catch (...) {
    spdlog::critical("after a relay fault the lamps could not be switched off");
  }
}

void LampGuard::verify_all_off() {
  const std::optional<std::vector<bool>> state = bank_->read_back();
  if (!state) {
    return;  // the bank cannot report its contacts (GPIO lines, most HATs)
  }
  for (std::size_t channel = 0; channel < state->size(); ++channel) {
    if ((*state)[channel]) {
      throw HardwareFault(FaultCode::ReadBackMismatch,
                          name_of(static_cast<int>(channel)) +
                              " still reads on after every lamp was switched off: its relay may "
                              "be stuck or welded; switch the lamps' mains supply off and check "
                              "the relay board");
    }
  }
}

bool LampGuard::reads_on(int channel) {
  const std::optional<std::vector<bool>> state = bank_->read_back();
  return state && static_cast<std::size_t>(channel) < state->size() &&
         (*state)[static_cast<std::size_t>(channel)];
}

void LampGuard::replan() {
  ++changes_;
  wake_.notify_all();
}

void LampGuard::record(int channel, bool on, const char* reason) {
  LampSwitchRecord entry;
  entry.steady = Clock::now();
  entry.system = std::chrono::system_clock::now();
  entry.channel = channel;
  const auto index = static_cast<std::size_t>(channel);
  entry.lamp = index < settings_.lamp_of_channel.size() ? settings_.lamp_of_channel[index] : "";
  entry.on = on;
  entry.reason = reason;
  log_.push_back(std::move(entry));
  replan();
}

// ---- the timer thread -------------------------------------------------------

void LampGuard::run_timer(std::stop_token stop) {
  Lock lock(mutex_);
  while (!stop.stop_requested()) {
    std::vector<HardwareFault> tripped;
    enforce_on_time(Clock::now(), tripped);
    enforce_interlock(lock, tripped);
    retry_failed_all_off();
    if (!tripped.empty()) {
      lock.unlock();
      report(tripped);
      lock.lock();
      continue;
    }
    const std::uint64_t seen = changes_;
    wake_.wait_until(lock, stop, next_wake(Clock::now()), [&] { return changes_ != seen; });
  }
}

void LampGuard::enforce_on_time(Clock::time_point now, std::vector<HardwareFault>& tripped) {
  if (retry_all_off_) {
    return;  // already tripped and reported; retry_failed_all_off keeps at it
  }
  std::string overdue;
  for (int channel = 0; channel < channel_count_; ++channel) {
    const auto& since = on_since_[static_cast<std::size_t>(channel)];
    if (since && now - *since >= settings_.max_on_time) {
      overdue += (overdue.empty() ? "" : ", ") + name_of(channel) + " was on for " +
                 std::to_string(ms_since(*since, now)) + " ms";
    }
  }
  if (overdue.empty()) {
    return;
  }
  tripped.push_back(trip(FaultCode::OnTimeExceeded,
                         overdue + ", beyond the " + std::to_string(settings_.max_on_time.count()) +
                             " ms limit (timing.max_lamp_on_ms): the lamp guard switched every "
                             "lamp off; the capture that lit it did not switch it off in time",
                         "on-time limit"));
}

void LampGuard::enforce_interlock(Lock& lock, std::vector<HardwareFault>& tripped) {
  if (!interlock_ || count_on() == 0 || retry_all_off_) {
    return;
  }
  lock.unlock();
  const std::optional<std::string> open = interlock_open_reason();
  lock.lock();
  if (!open || count_on() == 0) {
    return;
  }
  const std::string on = names_on();
  tripped.push_back(trip(FaultCode::Interlock,
                         *open + " while " + on +
                             " on: the lamp guard switched every lamp off; close the door "
                             "before capturing again",
                         "interlock opened"));
}

void LampGuard::retry_failed_all_off() {
  if (!retry_all_off_ || *retry_all_off_ > Clock::now()) {
    return;
  }
  try {
    switch_all_off("retry after a failed switch-off");
  } catch (const std::exception&) {
    // Logged by switch_all_off, which also set the next retry.
  }
}

HardwareFault LampGuard::trip(FaultCode code, std::string message, const char* reason) {
  try {
    switch_all_off(reason);
  } catch (const std::exception& error) {
    message += "; switching the lamps off failed too (" + std::string(error.what()) +
               "): switch the lamps' mains supply off";
  }
  spdlog::error("{}", message);
  HardwareFault fault(code, message);
  if (!fault_) {
    fault_ = fault;  // an earlier fault nobody has seen yet stays the one reported
  }
  return fault;
}

void LampGuard::report(const std::vector<HardwareFault>& tripped) const {
  if (!on_fault_) {
    return;
  }
  for (const HardwareFault& fault : tripped) {
    try {
      on_fault_(fault);
    } catch (const std::exception& error) {
      spdlog::error("the lamp guard's fault callback threw: {}", error.what());
    }
  }
}

LampGuard::Clock::time_point LampGuard::next_wake(Clock::time_point now) const {
  if (retry_all_off_) {
    return *retry_all_off_;  // nothing else can be done before the bank answers
  }
  Clock::time_point wake = now + kIdleWake;
  for (const auto& since : on_since_) {
    if (since) {
      wake = std::min(wake, *since + settings_.max_on_time);
    }
  }
  if (interlock_ && count_on() > 0) {
    wake = std::min(wake, now + settings_.interlock_poll);
  }
  return wake;
}

}  // namespace horizon::drivers
