// GET /events?after=N: the event bus as server-sent events. A browser's
// EventSource that reconnects sends Last-Event-ID, which then says where to
// resume (the URL's ?after= is the one it first opened with).

#include "routes_internal.hpp"

namespace horizon::daemon::api::detail {

namespace {

std::uint64_t after_of(const RouteContext& context, const ApiRequest& request) {
  const bool resuming = request.last_event_id.has_value();
  const std::optional<std::string> after =
      resuming ? request.last_event_id : request.query_value("after");
  if (!after) {
    return context.events.last_sequence();  // only new events
  }
  std::size_t used = 0;
  std::uint64_t value = 0;
  try {
    value = std::stoull(*after, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (after->empty() || used != after->size() || after->front() == '-') {
    throw ApiError(400, "invalid_argument",
                   std::string(resuming ? "the Last-Event-ID header" : "after") +
                       " must be an event number (0 for the whole history), not \"" + *after +
                       "\"");
  }
  return value;
}

// One stream's reader: each call sends what arrived, or a keep-alive comment
// when the keep-alive interval passed without an event.
class EventReader {
 public:
  EventReader(const RouteContext& context, std::uint64_t after)
      : events_(context.events), keep_alive_(context.keep_alive), after_(after) {}

  std::optional<std::string> next(std::stop_token stop) {
    const EventBus::Batch batch = events_.wait_after(after_, keep_alive_, stop);
    if (batch.closed || stop.stop_requested()) {
      return std::nullopt;
    }
    std::string text;
    if (batch.missed > 0) {
      text += ": missed " + std::to_string(batch.missed) + " events (beyond the history)\n\n";
    }
    for (const Event& event : batch.events) {
      text += to_sse(event);
      after_ = event.sequence;
    }
    return text.empty() ? ": keep-alive\n\n" : text;
  }

 private:
  const EventBus& events_;
  std::chrono::milliseconds keep_alive_;
  std::uint64_t after_;
};

}  // namespace

void add_event_routes(HttpServer& server, const Context& context) {
  server.stream("/events", [context](const ApiRequest& request) -> StreamNext {
    auto reader = std::make_shared<EventReader>(*context, after_of(*context, request));
    return [context, reader](std::stop_token stop) { return reader->next(std::move(stop)); };
  });
}

}  // namespace horizon::daemon::api::detail
