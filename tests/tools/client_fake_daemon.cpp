#include "client_fake_daemon.hpp"

#include <stdexcept>

namespace horizon::client::fakes {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;

std::string target_of(const httplib::Request& request) {
  std::string target = request.path;
  char separator = '?';
  for (const auto& [key, value] : request.params) {
    target += separator + key + "=" + value;
    separator = '&';
  }
  return target;
}

}  // namespace

void FakeDaemon::reply_error(httplib::Response& response, int status, const std::string& code,
                             const std::string& message) {
  response.status = status;
  response.set_content(json{{"code", code}, {"message", message}}.dump(), "application/json");
}

void publish_progress(FakeDaemon& daemon, const std::string& step, double fraction) {
  daemon.publish("progress", {{"job", "capture"},
                              {"id", daemon.job_id},
                              {"step", step},
                              {"lamp", ""},
                              {"images_done", 1},
                              {"images_total", 9},
                              {"fraction", fraction}});
}

void publish_job_done(FakeDaemon& daemon, const std::string& state, json failure) {
  daemon.publish(
      "job_done",
      {{"job", "capture"}, {"id", daemon.job_id}, {"state", state}, {"failure", failure}});
  // As horizond: the job slot is free, then the state says so.
  daemon.publish("state", {{"state", "idle"}, {"job", nullptr}, {"id", ""}});
}

FakeDaemon::FakeDaemon() {
  on_start = [](FakeDaemon& daemon, const httplib::Request&, httplib::Response& response) {
    daemon.publish("state",
                   {{"state", "waiting_for_operator"}, {"job", "capture"}, {"id", daemon.job_id}});
    daemon.publish("prompt",
                   {{"id", 7}, {"kind", "place_target"}, {"message", "Place the target."}});
    response.status = 202;
    response.set_content(json{{"id", daemon.job_id}}.dump(), "application/json");
  };
  on_continue = [](FakeDaemon& daemon, const httplib::Request&, httplib::Response& response) {
    daemon.publish("prompt_closed", {{"id", 7}, {"kind", "place_target"}, {"outcome", "continue"}});
    publish_progress(daemon, "dark frame", 0.1);
    publish_progress(daemon, "target under lamp N", 0.2);
    publish_progress(daemon, "pipeline: shadows", 0.9);
    publish_job_done(daemon, "complete");
    response.set_content("{}", "application/json");
  };
  on_cancel = [](FakeDaemon& daemon, const httplib::Request&, httplib::Response& response) {
    publish_job_done(daemon, "interrupted", {{"code", "cancelled"}, {"message", "cancelled"}});
    response.set_content(json{{"cancelled", true}}.dump(), "application/json");
  };
  add_routes();
  port_ = server_.bind_to_any_port("127.0.0.1");
  if (port_ <= 0)
    throw std::runtime_error("the fake daemon cannot bind 127.0.0.1");
  thread_ = std::thread([this] { server_.listen_after_bind(); });
  // stop() before the accept loop runs would never return.
  while (!server_.is_running())
    std::this_thread::sleep_for(1ms);
}

FakeDaemon::~FakeDaemon() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  changed_.notify_all();
  server_.stop();
  thread_.join();
}

void FakeDaemon::record(const httplib::Request& request) {
  std::lock_guard lock(mutex_);
  requests_.push_back({request.method, target_of(request), request.body,
                       request.get_header_value("Authorization")});
}

std::vector<RecordedRequest> FakeDaemon::requests() const {
  std::lock_guard lock(mutex_);
  return requests_;
}

std::vector<std::string> FakeDaemon::request_lines() const {
  std::vector<std::string> lines;
  for (const RecordedRequest& request : requests()) {
    lines.push_back(request.method + " " + request.target);
  }
  return lines;
}

std::uint64_t FakeDaemon::publish(const std::string& type, json data) {
  std::lock_guard lock(mutex_);
  const std::uint64_t sequence = ++last_;
  events_.emplace_back(sequence, "id: " + std::to_string(sequence) + "\nevent: " + type +
                                     "\ndata: " + data.dump() + "\n\n");
  changed_.notify_all();
  return sequence;
}

void FakeDaemon::set_status(json value) {
  std::lock_guard lock(mutex_);
  status = std::move(value);
}

void FakeDaemon::drop_streams() {
  std::lock_guard lock(mutex_);
  ++stream_generation_;
  changed_.notify_all();
}

// The SSE text of the events after `cursor`; false when the stream should end.
bool FakeDaemon::next_events(std::uint64_t& cursor, std::uint64_t generation, std::string& out) {
  std::unique_lock lock(mutex_);
  changed_.wait_for(
      lock, 50ms, [&] { return stopping_ || generation != stream_generation_ || last_ > cursor; });
  if (stopping_ || generation != stream_generation_)
    return false;
  for (const auto& [sequence, text] : events_) {
    if (sequence > cursor)
      out += text;
  }
  cursor = last_;
  if (out.empty())
    out = ": keep-alive\n\n";
  return true;
}

void FakeDaemon::add_routes() {
  server_.Get("/status", [this](const httplib::Request& request, httplib::Response& response) {
    record(request);
    std::lock_guard lock(mutex_);
    response.set_content(status.dump(), "application/json");
  });
  server_.Get("/sessions", [this](const httplib::Request& request, httplib::Response& response) {
    record(request);
    std::lock_guard lock(mutex_);
    response.set_content(json{{"sessions", sessions}}.dump(), "application/json");
  });
  server_.Get(R"(/sessions/([^/]+))",
              [this](const httplib::Request& request, httplib::Response& response) {
                record(request);
                response.set_content(json{{"id", request.matches[1]}, {"state", "complete"}}.dump(),
                                     "application/json");
              });
  const auto start = [this](const httplib::Request& request, httplib::Response& response) {
    record(request);
    on_start(*this, request, response);
  };
  server_.Post("/sessions", start);
  server_.Post("/calibrations", start);
  server_.Post(R"(/sessions/([^/]+)/resume)", start);
  server_.Post("/continue", [this](const httplib::Request& request, httplib::Response& response) {
    record(request);
    on_continue(*this, request, response);
  });
  server_.Post("/cancel", [this](const httplib::Request& request, httplib::Response& response) {
    record(request);
    on_cancel(*this, request, response);
  });
  server_.Get("/events", [this](const httplib::Request& request, httplib::Response& response) {
    record(request);
    std::uint64_t cursor = 0;
    std::uint64_t generation = 0;
    {
      // Like the daemon: the starting point is fixed before the headers go out.
      std::lock_guard lock(mutex_);
      cursor = request.has_param("after") ? std::stoull(request.get_param_value("after")) : last_;
      generation = stream_generation_;
    }
    response.set_chunked_content_provider(
        "text/event-stream",
        [this, cursor, generation](std::size_t, httplib::DataSink& sink) mutable {
          std::string text;
          if (!next_events(cursor, generation, text)) {
            sink.done();
            return true;
          }
          return sink.write(text.data(), text.size());
        });
  });
}

}  // namespace horizon::client::fakes
