#include <iomanip>
#include <sstream>

#include "horizon/client/info.hpp"
#include "json_fields.hpp"

namespace horizon::client {
namespace {

using nlohmann::json;

const json& session_list(const json& reply) {
  if (reply.is_object() && reply.contains("sessions"))
    return reply["sessions"];
  return reply;
}

std::string note_of(const json& session) {
  const json failure =
      session.is_object() && session.contains("failure") ? session["failure"] : json();
  std::string note = string_field(failure, "message");
  const std::string code = string_field(failure, "code");
  if (!code.empty())
    note = code + (note.empty() ? "" : ": " + note);
  if (note.empty() && string_field(session, "state") == "interrupted") {
    note = "resume with `horizon resume " + string_field(session, "id") + "`";
  }
  return note;
}

}  // namespace

std::string format_sessions(const json& reply) {
  const json& sessions = session_list(reply);
  if (!sessions.is_array() || sessions.empty()) {
    return "no sessions yet: `horizon capture` makes one\n";
  }
  std::size_t id_width = 2;
  for (const json& session : sessions) {
    id_width = std::max(id_width, string_field(session, "id").size());
  }
  std::ostringstream out;
  out << std::left << std::setw(static_cast<int>(id_width + 2)) << "ID" << std::setw(13) << "STATE"
      << std::setw(22) << "CREATED"
      << "NOTE\n";
  for (const json& session : sessions) {
    out << std::setw(static_cast<int>(id_width + 2)) << string_field(session, "id") << std::setw(13)
        << string_field(session, "state") << std::setw(22) << string_field(session, "created")
        << note_of(session) << "\n";
  }
  return out.str();
}

int run_status(DaemonClient& daemon, bool as_json, std::ostream& out, std::ostream& errors) {
  try {
    const json status = daemon.get("/status");
    out << (as_json ? status.dump(2) + "\n" : format_status(status));
    return 0;
  } catch (const ClientError& error) {
    errors << "horizon: " << error.what() << "\n";
    return 1;
  }
}

int run_sessions(DaemonClient& daemon, bool as_json, std::ostream& out, std::ostream& errors) {
  try {
    const json sessions = daemon.get("/sessions");
    out << (as_json ? sessions.dump(2) + "\n" : format_sessions(sessions));
    return 0;
  } catch (const ClientError& error) {
    errors << "horizon: " << error.what() << "\n";
    return 1;
  }
}

int run_cancel(DaemonClient& daemon, std::ostream& out, std::ostream& errors) {
  try {
    // {"cancelled": false} when nothing ran: a cancel is idempotent, not an error.
    const json reply = daemon.post("/cancel");
    if (bool_field(reply, "cancelled") == false) {
      out << "no job was running; every lamp is off\n";
    } else {
      out << "cancelled the running job: horizond switched every lamp off\n";
    }
    return 0;
  } catch (const ClientError& error) {
    errors << "horizon: " << error.what() << "\n";
    return 1;
  }
}

}  // namespace horizon::client
