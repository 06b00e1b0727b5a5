// /sim/*: the simulated bench's faults, scene and relay log (sim rigs only).

#include <chrono>
#include <functional>
#include <set>
#include <vector>

#include "horizon/sim/bench.hpp"
#include "horizon/sim/scene.hpp"
#include "horizon/sim/sim_camera.hpp"
#include "horizon/sim/sim_relay_bank.hpp"
#include "routes_internal.hpp"

namespace horizon::daemon::api::detail {

using nlohmann::json;

namespace {

int count_of(const json& value, const std::string& key) {
  if (!value.is_number_integer() || value.get<long long>() < 0 || value.get<long long>() > 1000) {
    throw ApiError(400, "invalid_argument", key + " must be a count from 0 to 1000");
  }
  return value.get<int>();
}

int channel_of(const RouteContext& context, const json& value, const std::string& key) {
  if (!value.is_string()) {
    throw ApiError(400, "invalid_argument", key + " must be a lamp name (N, NE, ... NW)");
  }
  try {
    return context.rig.lamp(value.get<std::string>()).relay_channel;
  } catch (const std::out_of_range&) {
    throw ApiError(400, "invalid_argument",
                   key + ": the rig has no lamp \"" + value.get<std::string>() + "\"");
  }
}

// Checks the whole body first, so a bad key applies none of the faults.
void check_fault_keys(const json& body) {
  static const std::set<std::string> known = {"camera_timeouts", "dropped_frames", "overexposed",
                                              "dead_lamp",       "stuck_relay",    "unplug_relays",
                                              "repair"};
  if (!body.is_object() || body.empty()) {
    throw ApiError(400, "invalid_argument", "the body must be an object of faults (docs/api.md)");
  }
  for (const auto& [key, value] : body.items()) {
    if (known.count(key) == 0) {
      throw ApiError(400, "invalid_argument", "no sim fault named \"" + key + "\"");
    }
  }
}

ApiReply inject_faults(const RouteContext& context, const ApiRequest& request) {
  const json body = request.json();
  check_fault_keys(body);
  const SimControls& sim = *context.sim;
  // Validate every value before applying any.
  std::vector<std::function<void()>> apply;
  for (const auto& [key, value] : body.items()) {
    if (key == "camera_timeouts") {
      apply.emplace_back([&sim, n = count_of(value, key)] { sim.camera->inject_timeouts(n); });
    } else if (key == "dropped_frames") {
      apply.emplace_back(
          [&sim, n = count_of(value, key)] { sim.camera->inject_dropped_frames(n); });
    } else if (key == "overexposed") {
      apply.emplace_back([&sim, n = count_of(value, key)] { sim.camera->inject_overexposure(n); });
    } else if (key == "dead_lamp") {
      apply.emplace_back([&sim, c = channel_of(context, value, key)] { sim.relays->kill_lamp(c); });
    } else if (key == "stuck_relay") {
      apply.emplace_back([&sim, c = channel_of(context, value, key)] { sim.relays->stick(c); });
    } else if (key == "repair") {
      apply.emplace_back([&sim, c = channel_of(context, value, key)] { sim.relays->repair(c); });
    } else if (key == "unplug_relays") {
      if (!value.is_boolean()) {
        throw ApiError(400, "invalid_argument", "unplug_relays must be true or false");
      }
      if (value.get<bool>()) {
        apply.emplace_back([&sim] { sim.relays->unplug(); });
      } else {
        apply.emplace_back([&sim] { sim.relays->plug_in(); });
      }
    }
  }
  for (const auto& step : apply) {
    step();
  }
  return ApiReply::json({{"applied", body}});
}

ApiReply set_scene(const RouteContext& context, const ApiRequest& request) {
  const json body = request.json();
  if (!body.is_object() || !body.contains("scene") || !body["scene"].is_string()) {
    throw ApiError(400, "invalid_argument", "the body must be {\"scene\": \"PRESET or FILE\"}");
  }
  sim::Scene scene;
  try {
    scene = sim::load_scene(body["scene"].get<std::string>());
  } catch (const std::exception& error) {
    throw ApiError(400, "invalid_argument", error.what());
  }
  sim::SimBench& bench = *context.sim->bench;
  // place_scene also puts it down; whatever stood on the bench goes back.
  const sim::Target placed = bench.placed();
  bench.place_scene(std::move(scene));
  if (placed != sim::Target::Scene) {
    bench.place(placed);
  }
  return ApiReply::json({{"scene", bench.scene_name()}});
}

long long steady_ms(std::chrono::steady_clock::time_point time) {
  return std::chrono::duration_cast<std::chrono::milliseconds>(time.time_since_epoch()).count();
}

ApiReply relays(const RouteContext& context) {
  json log = json::array();
  for (const sim::RelaySwitch& entry : context.sim->relays->log()) {
    // Microseconds too, for tests that measure how fast a cancel switches off.
    log.push_back({{"t_ms", steady_ms(entry.time)},
                   {"t_us", std::chrono::duration_cast<std::chrono::microseconds>(
                                entry.time.time_since_epoch())
                                .count()},
                   {"channel", entry.channel},
                   {"on", entry.on},
                   {"applied", entry.applied}});
  }
  return ApiReply::json({{"contacts", context.sim->relays->contacts()}, {"log", log}});
}

}  // namespace

void add_sim_routes(HttpServer& server, const Context& context) {
  server.post("/sim/faults", guarded([context](const ApiRequest& request) {
                return inject_faults(*context, request);
              }));
  server.post("/sim/scene", guarded([context](const ApiRequest& request) {
                return set_scene(*context, request);
              }));
  server.get("/sim/relays", guarded([context](const ApiRequest&) { return relays(*context); }));
}

}  // namespace horizon::daemon::api::detail
