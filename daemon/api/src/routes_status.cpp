// GET /status, POST /continue, POST /cancel.

#include <algorithm>

#include "horizon/common/version.hpp"
#include "routes_internal.hpp"

namespace horizon::daemon::api::detail {

using nlohmann::json;

namespace {

constexpr double kSecondsPerHour = 3600.0;

json lamps_json(const RouteContext& context) {
  const std::vector<int> on = context.guard.channels_on();
  const std::map<std::string, LampUsage> usage = context.ledger.all();
  json lamps = json::array();
  for (const config::Lamp& lamp : context.rig.lamps) {
    const auto found = usage.find(lamp.name);
    const LampUsage used = found == usage.end() ? LampUsage{} : found->second;
    lamps.push_back({{"name", lamp.name},
                     {"channel", lamp.relay_channel},
                     {"on", std::find(on.begin(), on.end(), lamp.relay_channel) != on.end()},
                     {"on_hours", used.on_seconds / kSecondsPerHour},
                     {"switch_ons", used.switch_ons},
                     {"past_rated_life", used.past_rated_life}});
  }
  return lamps;
}

ApiReply status(const RouteContext& context) {
  json calibration = current_calibration_json(context.store, context.rig);
  json warnings = json::array();
  if (const std::optional<std::string> locked_out = context.guard.locked_out()) {
    warnings.push_back(*locked_out);
  }
  for (const std::string& warning : context.ledger.warnings()) {
    warnings.push_back(warning);
  }
  if (!calibration.is_null() && calibration["warning"].is_string()) {
    warnings.push_back(calibration["warning"]);
  }
  return ApiReply::json({{"sequencer", to_json(context.sequencer.status())},
                         {"lamps", lamps_json(context)},
                         {"calibration", calibration},
                         {"warnings", warnings},
                         {"rig", context.rig.name},
                         {"version", std::string(horizon::version())}});
}

std::optional<std::uint64_t> prompt_id_of(const json& body) {
  if (!body.is_object() || !body.contains("prompt_id") || body["prompt_id"].is_null()) {
    return std::nullopt;
  }
  if (!body["prompt_id"].is_number_unsigned()) {
    throw ApiError(400, "invalid_argument",
                   "prompt_id must be a prompt's number (see GET /status)");
  }
  return body["prompt_id"].get<std::uint64_t>();
}

// POST /continue: the pending prompt, whichever job asked it.
ApiReply answer_pending_prompt(const RouteContext& context, const ApiRequest& request) {
  const std::optional<std::uint64_t> prompt_id = prompt_id_of(request.json());
  if (!context.sequencer.answer_prompt(prompt_id)) {
    throw ApiError(409, "no_prompt",
                   prompt_id ? "prompt " + std::to_string(*prompt_id) + " is not the one pending"
                             : std::string("no prompt is waiting for the operator"));
  }
  return ApiReply::json({{"answered", true}});
}

}  // namespace

void add_status_routes(HttpServer& server, const Context& context) {
  // The priority lane: these answer within 100 ms whatever the general lane is doing.
  server.get("/status", guarded([context](const ApiRequest&) { return status(*context); }),
             Lane::priority);
  server.post("/continue", guarded([context](const ApiRequest& request) {
                return answer_pending_prompt(*context, request);
              }),
              Lane::priority);
  // Idempotent: a cancel when nothing runs is harmless, so it is not an error.
  server.post("/cancel", guarded([context](const ApiRequest&) {
                return ApiReply::json({{"cancelled", context->sequencer.cancel()}});
              }),
              Lane::priority);
}

}  // namespace horizon::daemon::api::detail
