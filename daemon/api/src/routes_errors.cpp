#include <map>

#include "horizon/daemon/store/ids.hpp"
#include "horizon/daemon/store/store_error.hpp"
#include "routes_internal.hpp"

namespace horizon::daemon::api::detail {

int http_status_of(std::string_view code) {
  // The one table of docs/api.md's "Errors"; a code missing here is a 500, so
  // a new code shows up in the tests rather than as a wrong 4xx.
  static const std::map<std::string_view, int> statuses = {
      // The routes' refusals.
      {"malformed_json", 400},
      {"invalid_id", 400},
      {"invalid_argument", 400},
      {"not_found", 404},
      {"busy", 409},
      {"no_calibration", 409},
      {"calibration_incomplete", 409},
      {"not_resumable", 409},
      {"wrong_state", 409},
      {"image_exists", 409},
      {"no_prompt", 409},
      {"session_unreadable", 409},
      {"session_damaged", 409},
      {"calibration_unreadable", 409},
      {"calibration_damaged", 409},
      {"locked_out", 409},
      {"disk_full", 507},
      // The HTTP layer's, before any route (http_wire.cpp).
      {"malformed_request", 400},
      {"bad_host", 400},
      {"invalid_path", 400},
      {"bad_content_length", 400},
      {"unauthorized", 401},
      {"foreign_host", 403},
      {"no_such_route", 404},
      {"method_not_allowed", 405},
      {"request_timeout", 408},
      {"length_required", 411},
      {"chunked_body_refused", 411},
      {"body_too_large", 413},
      {"uri_too_long", 414},
      {"expectation_failed", 417},
      {"headers_too_large", 431},
      {"internal_error", 500},
      {"too_many_streams", 503},
      {"too_many_connections", 503},
      {"overloaded", 503},
  };
  const auto found = statuses.find(code);
  return found == statuses.end() ? 500 : found->second;
}

RouteHandler guarded(RouteHandler handler) {
  return [handler = std::move(handler)](const ApiRequest& request) {
    try {
      return handler(request);
    } catch (const SequencerRefusal& refusal) {
      throw ApiError(http_status_of(refusal.code()), refusal.code(), refusal.what());
    } catch (const StoreError& error) {
      const std::string code(code_name(error.code()));
      throw ApiError(http_status_of(code), code, error.what());
    }
  };
}

void require_id(const std::string& id, const char* kind) {
  if (const auto problem = id_problem(id)) {
    throw ApiError(400, "invalid_id", "\"" + id + "\" is not a valid " + kind + " id: " + *problem);
  }
}

}  // namespace horizon::daemon::api::detail
