// GET/POST /calibrations, GET /calibrations/{id}.

#include "routes_internal.hpp"

namespace horizon::daemon::api::detail {

using nlohmann::json;

std::string name_of(const ApiRequest& request) {
  const json body = request.json();
  if (!body.is_object()) {
    throw ApiError(400, "invalid_argument",
                   "the body must be a JSON object, e.g. {\"name\": \"...\"}");
  }
  const json name = body.value("name", json(""));
  if (!name.is_string()) {
    throw ApiError(400, "invalid_argument", "\"name\" must be a string");
  }
  return name.get<std::string>();
}

void add_calibration_routes(HttpServer& server, const Context& context) {
  server.get("/calibrations", guarded([context](const ApiRequest&) {
               json sets = json::array();
               for (const CalibrationInfo& info : context->store.calibrations()) {
                 sets.push_back(calibration_json(info, context->rig));
               }
               return ApiReply::json({{"calibrations", sets}});
             }));
  server.post("/calibrations", guarded([context](const ApiRequest& request) {
                const std::string id = context->sequencer.start_calibration(name_of(request));
                return ApiReply::json({{"id", id}}, 202);
              }));
  server.get(
      "/calibrations/([^/]+)", guarded([context](const ApiRequest& request) {
        const std::string& id = request.captures.at(0);
        require_id(id, "calibration");
        return ApiReply::json(calibration_json(context->store.calibration(id), context->rig));
      }));
}

}  // namespace horizon::daemon::api::detail
