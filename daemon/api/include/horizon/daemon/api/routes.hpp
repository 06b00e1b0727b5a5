#pragma once

// horizond's routes (docs/api.md) on an HttpServer: status, calibrations,
// sessions, their maps, preview and relight, the event stream, and on a sim rig
// the bench's fault controls. Every SequencerRefusal and StoreError is mapped
// onto its HTTP status in one place (routes_errors.cpp).

#include <chrono>
#include <memory>

#include "horizon/config/rig_config.hpp"
#include "horizon/daemon/api/http_server.hpp"
#include "horizon/daemon/event_bus.hpp"
#include "horizon/daemon/lamp_ledger.hpp"
#include "horizon/daemon/sequencer.hpp"
#include "horizon/daemon/store/session_store.hpp"
#include "horizon/drivers/lamp_guard.hpp"

namespace horizon::sim {
class SimBench;
class SimCamera;
class SimRelayBank;
}  // namespace horizon::sim

namespace horizon::daemon::api {

// The simulated bench behind a sim rig's backends, for /sim/*. The pointers
// are owned by the daemon (the relays by the lamp guard) and outlive the server.
struct SimControls {
  std::shared_ptr<sim::SimBench> bench;
  sim::SimRelayBank* relays = nullptr;
  sim::SimCamera* camera = nullptr;
};

struct RouteContext {
  Sequencer& sequencer;
  SessionStore& store;
  drivers::LampGuard& guard;
  LampLedger& ledger;
  EventBus& events;
  const config::RigConfig& rig;
  // Null on a real rig: the /sim routes then do not exist (404).
  const SimControls* sim = nullptr;
  // A comment line on an idle event stream, so proxies and clients see it alive.
  std::chrono::milliseconds keep_alive{std::chrono::seconds(10)};
};

// Registers every route of docs/api.md. The context's references must outlive
// the server.
void add_routes(HttpServer& server, const RouteContext& context);

}  // namespace horizon::daemon::api
