#include "horizon/daemon/app/daemon.hpp"

#include <spdlog/spdlog.h>

#include <atomic>
#include <stop_token>
#include <thread>

#include "daemon_parts.hpp"
#include "guardian_watch.hpp"
#include "horizon/daemon/event_bus.hpp"
#include "horizon/daemon/lamp_ledger.hpp"
#include "horizon/daemon/operator_prompts.hpp"
#include "horizon/daemon/sequencer.hpp"
#include "horizon/daemon/store/session_store.hpp"
#include "horizon/daemon/store/store_error.hpp"
#include "horizon/drivers/lamp_guard.hpp"
#include "horizon/drivers/registry.hpp"

namespace horizon::daemon {

using namespace app_detail;

namespace {

// How long stop() lets a cancelled job write its session's final state.
constexpr std::chrono::seconds kJobWindDown{30};

void log_recovery(const RecoveryReport& report) {
  for (const std::string& line : report.lines()) {
    spdlog::warn("state directory recovery: {}", line);
  }
}

}  // namespace

// Members in the order they are built; destroyed in reverse.
struct Daemon::Parts {
  Parts(config::RigConfig rig_config, DaemonOptions daemon_options)
      : rig(std::move(rig_config)), options(std::move(daemon_options)) {
    if (options.state_dir) {
      rig.state_dir = *options.state_dir;
    }
    store = open_store();
    log_recovery(store->recovery());
    backends = drivers::open_rig_backends(rig, options.source, options.sim);
    sim = sim_controls(backends);
    guard = std::make_unique<drivers::LampGuard>(
        std::move(backends.relays), drivers::lamp_guard_settings(rig),
        drivers::interlock_of(backends.operator_input.get()),
        [this](const drivers::HardwareFault& fault) {
          spdlog::error("lamp guard: {}", fault.what());
          events.publish("warning", {{"message", fault.what()}});
        });
    std::vector<std::string> names;
    for (const config::Lamp& lamp : rig.lamps) {
      names.push_back(lamp.name);
    }
    ledger = std::make_unique<LampLedger>(rig.state_dir / "lamps.json", names, ledger_params(rig));
    prompts = std::make_unique<OperatorPrompts>(events, backends.operator_input.get());
    sequencer = make_sequencer();
    http = std::make_unique<api::HttpServer>(http_settings(rig, options));
    api::add_routes(*http, api::RouteContext{*sequencer, *store, *guard, *ledger, events, rig,
                                             sim ? &*sim : nullptr, options.keep_alive});
    if (options.guardian) {
      guardian_watch = std::make_unique<GuardianWatch>(
          *options.guardian, [this](const std::string& how) { guardian_lost(how); });
    }
  }

  // Safety first: without a guardian nothing would switch a lamp off if
  // horizond died now, so no lamp may go on until a restart brings a new one.
  void guardian_lost(const std::string& how) {
    const std::string reason =
        "the lamp guardian (pid " + std::to_string(options.guardian->pid()) + ") " + how +
        ": nothing would switch the lamps off if horizond died now, so no lamp may go on "
        "until horizond is restarted (systemctl restart horizond)";
    spdlog::error("{}", reason);
    guard->lock_out(reason);
    guardian_gone = true;
    events.publish("warning", {{"message", reason}});
  }

  std::unique_ptr<SessionStore> open_store() {
    try {
      return SessionStore::open(rig.state_dir);
    } catch (const StoreError& error) {
      throw StartupFailure(options.source + ": state_dir " + rig.state_dir.string() + ": " +
                           error.what());
    }
  }

  std::unique_ptr<Sequencer> make_sequencer() {
    SequencerSettings settings = sequencer_settings(rig);
    std::function<void()> heartbeat;
    const auto period = options.notifier ? options.notifier->watchdog_period() : std::nullopt;
    if (period) {
      settings.heartbeat_interval = heartbeat_interval_for(*period);
      // Pings start with READY=1: the manager expects READY before any ping.
      heartbeat = [this] {
        if (ready) {
          notify("WATCHDOG=1");
        }
      };
    }
    return std::make_unique<Sequencer>(
        SequencerParts{rig, *guard, *backends.camera, *store, *ledger, events, *prompts}, settings,
        sim ? sim_placer(sim->bench) : TargetPlacer{}, std::move(heartbeat));
  }

  void notify(const std::string& assignment) const {
    if (options.notifier) {
      options.notifier->notify(assignment);
    }
  }

  // STATUS= follows the sequencer: on every event, the status line if it changed.
  void relay_status(std::stop_token stop) const {
    std::string last;
    std::uint64_t after = events.last_sequence();
    for (;;) {
      std::string line = status_line(sequencer->status());
      if (guardian_gone) {
        line += " (lamps locked out: see the log)";
      }
      if (line != last) {
        notify("STATUS=" + line);
        last = line;
      }
      const EventBus::Batch batch = events.wait_after(after, std::chrono::seconds(1), stop);
      if (batch.closed || stop.stop_requested()) {
        return;
      }
      if (!batch.events.empty()) {
        after = batch.events.back().sequence;
      }
    }
  }

  config::RigConfig rig;
  DaemonOptions options;
  // Before the sequencer: its heartbeat reads it until the sequencer is gone.
  std::atomic<bool> ready{false};
  // Set by the guardian's watch; read by the STATUS= relay without taking the
  // lamp guard's lock, which a switching bank holds for milliseconds.
  std::atomic<bool> guardian_gone{false};
  EventBus events;  // first: the guard's fault callback publishes on it
  std::unique_ptr<SessionStore> store;
  drivers::RigBackends backends;
  std::optional<api::SimControls> sim;
  std::unique_ptr<drivers::LampGuard> guard;
  std::unique_ptr<LampLedger> ledger;
  std::unique_ptr<OperatorPrompts> prompts;
  std::unique_ptr<Sequencer> sequencer;
  std::unique_ptr<api::HttpServer> http;
  std::jthread status_relay;
  bool stopped = false;
  // Last, so it is gone before anything its report touches.
  std::unique_ptr<GuardianWatch> guardian_watch;
};

std::pair<std::string, int> parse_listen(const std::string& text) {
  const auto colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size()) {
    throw std::invalid_argument("--listen " + text +
                                ": expected ADDRESS:PORT, e.g. 127.0.0.1:8470");
  }
  std::string address = text.substr(0, colon);
  if (address.front() == '[' && address.back() == ']') {
    address = address.substr(1, address.size() - 2);
  }
  const std::string port_text = text.substr(colon + 1);
  std::size_t used = 0;
  int port = -1;
  try {
    port = std::stoi(port_text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != port_text.size() || port < 0 || port > 65535) {
    throw std::invalid_argument("--listen " + text + ": the port must be a number 0 .. 65535");
  }
  return {address, port};
}

Daemon::Daemon(config::RigConfig rig, DaemonOptions options) {
  const std::string source = options.source;
  try {
    parts_ = std::make_unique<Parts>(std::move(rig), std::move(options));
  } catch (const StartupFailure&) {
    throw;
  } catch (const drivers::StartupError& error) {
    throw StartupFailure(error.what());
  } catch (const drivers::HardwareFault& fault) {
    throw StartupFailure(source + ": relays: " + fault.what());
  } catch (const std::exception& error) {
    throw StartupFailure(source + ": " + error.what());
  }
}

Daemon::~Daemon() {
  stop();
}

void Daemon::start() {
  try {
    parts_->http->start();
  } catch (const std::exception& error) {
    throw StartupFailure(parts_->options.source + ": api: " + error.what());
  }
  spdlog::info("horizond: rig \"{}\" serving on port {}", parts_->rig.name, port());
  parts_->notify("READY=1");
  parts_->ready = true;
  parts_->status_relay = std::jthread(
      [parts = parts_.get()](std::stop_token stop) { parts->relay_status(std::move(stop)); });
}

void Daemon::stop() {
  Parts& parts = *parts_;
  if (parts.stopped) {
    return;
  }
  parts.stopped = true;
  parts.notify("STOPPING=1");
  parts.sequencer->cancel();  // lamps off at once, before anything else waits
  parts.http->stop();
  if (!parts.sequencer->wait_idle(kJobWindDown)) {
    spdlog::error("the cancelled job did not end within {} s", kJobWindDown.count());
  }
  parts.status_relay = {};
  try {
    parts.guard->all_off();
  } catch (const std::exception& error) {
    spdlog::error("switching every lamp off at shutdown failed: {}", error.what());
  }
  parts.events.close();
}

int Daemon::port() const {
  return parts_->http->port();
}

Sequencer& Daemon::sequencer() {
  return *parts_->sequencer;
}

api::HttpServer& Daemon::http() {
  return *parts_->http;
}

const api::SimControls* Daemon::sim() const {
  return parts_->sim ? &*parts_->sim : nullptr;
}

const RecoveryReport& Daemon::recovery() const {
  return parts_->store->recovery();
}

}  // namespace horizon::daemon
