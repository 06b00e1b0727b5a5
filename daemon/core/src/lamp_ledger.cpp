#include "horizon/daemon/lamp_ledger.hpp"

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "horizon/json/bounded_parse.hpp"

namespace horizon::daemon {

namespace {

constexpr const char* kFormat = "horizon-lamps/1";

bool past_life(double on_seconds, const LampLedgerParams& params) {
  return on_seconds >= params.bulb_life_hours * 3600.0;
}

}  // namespace

LampLedger::LampLedger(std::filesystem::path file, std::vector<std::string> lamp_names,
                       LampLedgerParams params, std::shared_ptr<const FileWriter> writer)
    : file_(std::move(file)),
      params_(params),
      disk_(std::move(writer), system_free_space(), file_.parent_path()) {
  for (std::string& name : lamp_names) {
    lamps_[std::move(name)];
  }
  load();
}

const LampLedger::Lamp& LampLedger::lamp_of(const std::string& name) const {
  const auto found = lamps_.find(name);
  if (found == lamps_.end()) {
    throw std::out_of_range("no lamp named '" + name + "' in the lamp ledger");
  }
  return found->second;
}

LampLedger::Lamp& LampLedger::lamp_of(const std::string& name) {
  return const_cast<Lamp&>(std::as_const(*this).lamp_of(name));
}

void LampLedger::load() {
  std::ifstream in(file_);
  if (!in) {
    return;  // first start: every bulb new
  }
  try {
    const nlohmann::json json = bounded_json::parse(in);
    if (json.at("format") != kFormat) {
      throw std::runtime_error("format is not " + std::string(kFormat));
    }
    for (const auto& [name, entry] : json.at("lamps").items()) {
      const auto found = lamps_.find(name);
      if (found == lamps_.end()) {
        continue;  // a lamp the rig no longer has
      }
      LampUsage& usage = found->second.usage;
      usage.on_seconds = entry.at("on_seconds").get<double>();
      usage.switch_ons = entry.at("switch_ons").get<std::uint64_t>();
      usage.past_rated_life = past_life(usage.on_seconds, params_);
    }
  } catch (const std::exception& error) {
    throw std::runtime_error("the lamp ledger " + file_.string() + " is damaged (" + error.what() +
                             "); fix or remove it to start the lamp-hours again");
  }
}

void LampLedger::save() const {
  nlohmann::json lamps = nlohmann::json::object();
  for (const auto& [name, lamp] : lamps_) {
    lamps[name] = {{"on_seconds", lamp.usage.on_seconds}, {"switch_ons", lamp.usage.switch_ons}};
  }
  const nlohmann::json json = {{"format", kFormat}, {"lamps", lamps}};
  disk_.write(file_, json.dump(2) + "\n", "the lamp ledger " + file_.filename().string());
}

void LampLedger::record(const std::string& name, Clock::time_point on, Clock::time_point off) {
  const std::lock_guard lock(mutex_);
  Lamp& lamp = lamp_of(name);
  const auto duration = std::max(off - on, Clock::duration::zero());
  lamp.usage.on_seconds += std::chrono::duration<double>(duration).count();
  lamp.usage.switch_ons += 1;
  lamp.usage.past_rated_life = past_life(lamp.usage.on_seconds, params_);
  lamp.recent.push_back({on, on + duration});
  while (!lamp.recent.empty() && lamp.recent.front().off < off - params_.duty_window) {
    lamp.recent.pop_front();
  }
  save();
}

LampUsage LampLedger::usage(const std::string& lamp) const {
  const std::lock_guard lock(mutex_);
  return lamp_of(lamp).usage;
}

std::map<std::string, LampUsage> LampLedger::all() const {
  const std::lock_guard lock(mutex_);
  std::map<std::string, LampUsage> out;
  for (const auto& [name, lamp] : lamps_) {
    out[name] = lamp.usage;
  }
  return out;
}

std::vector<std::string> LampLedger::warnings() const {
  const std::lock_guard lock(mutex_);
  std::vector<std::string> out;
  for (const auto& [name, lamp] : lamps_) {
    if (lamp.usage.past_rated_life) {
      std::ostringstream text;
      text.precision(0);
      text << std::fixed << "lamp " << name << " has been on for " << lamp.usage.on_seconds / 3600.0
           << " h, past its rated life of " << params_.bulb_life_hours
           << " h: replace the bulb before it fails mid-session";
      out.push_back(text.str());
    }
  }
  return out;
}

std::chrono::nanoseconds LampLedger::on_time_within(const Lamp& lamp, Clock::time_point from,
                                                    Clock::time_point to) const {
  std::chrono::nanoseconds total{0};
  for (const Period& period : lamp.recent) {
    const auto start = std::max(period.on, from);
    const auto end = std::min(period.off, to);
    if (end > start) {
      total += end - start;
    }
  }
  return total;
}

std::chrono::milliseconds LampLedger::cooling_wait(const std::string& name,
                                                   std::chrono::milliseconds planned,
                                                   Clock::time_point now) const {
  using std::chrono::milliseconds;
  const std::lock_guard lock(mutex_);
  const Lamp& lamp = lamp_of(name);
  const auto window = params_.duty_window;
  const auto budget = std::chrono::duration_cast<std::chrono::nanoseconds>(
      std::chrono::duration<double, std::milli>(params_.max_duty_cycle * window.count()));
  // The window that ends when the planned period ends must hold no more than
  // the budget. Waiting only slides that window past earlier periods, so the
  // on-time it holds shrinks as the wait grows: search for the shortest wait.
  const auto holds = [&](milliseconds wait) {
    const auto end = now + wait + planned;
    return on_time_within(lamp, end - window, end) + planned <= budget;
  };
  if (planned > budget) {
    // Never within budget: at least cool for a whole window first.
    milliseconds wait{0};
    for (const Period& period : lamp.recent) {
      const auto cooled = period.off + window - now;
      wait = std::max(wait, std::chrono::ceil<milliseconds>(cooled));
    }
    return wait;
  }
  if (holds(milliseconds{0})) {
    return milliseconds{0};
  }
  milliseconds low{0};
  milliseconds high = window;
  while (high - low > milliseconds{1}) {
    const milliseconds middle = low + (high - low) / 2;
    (holds(middle) ? high : low) = middle;
  }
  return high;
}

}  // namespace horizon::daemon
