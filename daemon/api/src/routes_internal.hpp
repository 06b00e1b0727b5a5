#pragma once

// Shared by the routes_*.cpp files: the one mapping of stable error codes onto
// HTTP statuses, the store's records as JSON, and each group's registration.

#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "horizon/daemon/api/routes.hpp"

namespace horizon::daemon::api::detail {

// The HTTP status of a stable code (docs/api.md, "Errors"); 500 when unknown.
int http_status_of(std::string_view code);

// Runs `handler`, turning the sequencer's refusals and the store's errors into
// ApiError with their code and the status http_status_of gives it.
RouteHandler guarded(RouteHandler handler);

// The optional {"name": "..."} of a POST that starts a job; 400 invalid_argument otherwise.
std::string name_of(const ApiRequest& request);

// 400 invalid_id unless `id` can name a session or calibration.
void require_id(const std::string& id, const char* kind);

nlohmann::json failure_json(const std::optional<Failure>& failure);
nlohmann::json missing_json(const MissingImages& missing);
nlohmann::json session_json(const SessionInfo& info);
nlohmann::json calibration_json(const CalibrationInfo& info, const config::RigConfig& rig);
// {id, age_s, warning} of the current calibration, or null.
nlohmann::json current_calibration_json(const SessionStore& store, const config::RigConfig& rig);

// Shared by every handler, so the caller's RouteContext need not outlive add_routes.
using Context = std::shared_ptr<const RouteContext>;

void add_status_routes(HttpServer& server, const Context& context);
void add_calibration_routes(HttpServer& server, const Context& context);
void add_session_routes(HttpServer& server, const Context& context);
void add_maps_routes(HttpServer& server, const Context& context);
void add_event_routes(HttpServer& server, const Context& context);
void add_sim_routes(HttpServer& server, const Context& context);

}  // namespace horizon::daemon::api::detail
