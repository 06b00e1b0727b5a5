// /sessions: list, start, get, continue, cancel, resume, delete.

#include <filesystem>

#include "horizon/json/bounded_parse.hpp"
#include "routes_internal.hpp"

namespace horizon::daemon::api::detail {

using nlohmann::json;

namespace {

// session.json as the store has it (every key, including those the store
// does not model): what is on disk, or newer when a full disk has kept the
// store from writing it yet. Null when it cannot be read.
json manifest_of(const RouteContext& context, const SessionInfo& info) {
  if (info.state == kUnreadable) {
    return nullptr;
  }
  return pipeline::session_manifest_to_json(context.store.session_manifest(info.id));
}

json session_detail(const RouteContext& context, const std::string& id) {
  const SessionInfo info = context.store.session(id);
  json out = session_json(info);
  out["manifest"] = manifest_of(context, info);
  const std::filesystem::path maps = context.store.maps_folder(id);
  out["maps"] = std::filesystem::exists(maps / "maps.json");
  out["preview"] = std::filesystem::exists(maps / "preview.png") ||
                   std::filesystem::exists(info.folder / "preview.png");
  return out;
}

// True when the sequencer's running job is this session's.
bool runs(const RouteContext& context, const std::string& id) {
  const SequencerStatus status = context.sequencer.status();
  return status.job && status.job != JobKind::Calibration && status.job_id == id;
}

// The session must exist (404) and have a valid id (400).
std::string existing_session(const RouteContext& context, const ApiRequest& request) {
  const std::string& id = request.captures.at(0);
  require_id(id, "session");
  context.store.session(id);
  return id;
}

ApiReply answer(const RouteContext& context, const ApiRequest& request) {
  const std::string id = existing_session(context, request);
  const SequencerStatus status = context.sequencer.status();
  if (!runs(context, id) || !status.prompt || !context.sequencer.answer_prompt(status.prompt->id)) {
    throw ApiError(409, "no_prompt", "no prompt of session " + id + " is waiting for the operator");
  }
  return ApiReply::json({{"answered", true}, {"prompt_id", status.prompt->id}});
}

ApiReply cancel(const RouteContext& context, const ApiRequest& request) {
  const std::string id = existing_session(context, request);
  if (!runs(context, id) || !context.sequencer.cancel()) {
    throw ApiError(409, "wrong_state", "session " + id + " is not being captured");
  }
  return ApiReply::json({{"cancelled", true}, {"id", id}});
}

ApiReply remove(const RouteContext& context, const ApiRequest& request) {
  const std::string id = existing_session(context, request);
  if (runs(context, id)) {
    throw ApiError(409, "wrong_state",
                   "session " + id + " is being captured; cancel it before deleting it");
  }
  context.store.delete_session(id);
  return ApiReply::json({{"deleted", id}});
}

}  // namespace

void add_session_routes(HttpServer& server, const Context& context) {
  server.get("/sessions", guarded([context](const ApiRequest&) {
               json sessions = json::array();
               for (const SessionInfo& info : context->store.sessions()) {
                 sessions.push_back(session_json(info));
               }
               return ApiReply::json({{"sessions", sessions}});
             }));
  server.post(
      "/sessions", guarded([context](const ApiRequest& request) {
        return ApiReply::json({{"id", context->sequencer.start_capture(name_of(request))}}, 202);
      }));
  server.get("/sessions/([^/]+)", guarded([context](const ApiRequest& request) {
               const std::string& id = request.captures.at(0);
               require_id(id, "session");
               return ApiReply::json(session_detail(*context, id));
             }));
  server.post("/sessions/([^/]+)/continue",
              guarded([context](const ApiRequest& request) { return answer(*context, request); }),
              Lane::priority);
  server.post("/sessions/([^/]+)/cancel",
              guarded([context](const ApiRequest& request) { return cancel(*context, request); }),
              Lane::priority);
  server.post("/sessions/([^/]+)/resume", guarded([context](const ApiRequest& request) {
                const std::string& id = request.captures.at(0);
                require_id(id, "session");
                return ApiReply::json({{"id", context->sequencer.resume(id)}}, 202);
              }));
  server.del("/sessions/([^/]+)",
             guarded([context](const ApiRequest& request) { return remove(*context, request); }));
}

}  // namespace horizon::daemon::api::detail
