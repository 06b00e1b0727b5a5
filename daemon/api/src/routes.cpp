#include "horizon/daemon/api/routes.hpp"

#include "routes_internal.hpp"

namespace horizon::daemon::api {

namespace {

// Registered last: a path under /sessions or /calibrations that no route took.
// The target is percent-decoded before matching (http_target.cpp), so
// "..%2F" arrives here as "../" and is refused as an id (400) rather than
// passing for an unknown route (404).
ApiReply unmatched(const ApiRequest& request) {
  const std::string& rest = request.captures.at(1);
  const std::string id = rest.substr(0, rest.find('/'));
  detail::require_id(id, request.captures.at(0) == "sessions" ? "session" : "calibration");
  if (rest.find("..") != std::string::npos) {
    throw ApiError(400, "invalid_argument", "\"" + rest + "\" is not a path of this API");
  }
  throw ApiError(404, "no_such_route", "no route " + request.method + " " + request.path);
}

void add_unmatched_routes(HttpServer& server) {
  const std::string pattern = "/(sessions|calibrations)/(.*)";
  server.get(pattern, unmatched);
  server.post(pattern, unmatched);
  server.del(pattern, unmatched);
}

}  // namespace

void add_routes(HttpServer& server, const RouteContext& route_context) {
  const auto context = std::make_shared<const RouteContext>(route_context);
  detail::add_status_routes(server, context);
  detail::add_calibration_routes(server, context);
  detail::add_session_routes(server, context);
  detail::add_maps_routes(server, context);
  detail::add_event_routes(server, context);
  if (context->sim != nullptr) {
    detail::add_sim_routes(server, context);
  }
  add_unmatched_routes(server);
}

}  // namespace horizon::daemon::api
