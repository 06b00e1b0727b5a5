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

// On one line: an unreadable manifest's reason lists one problem per line.
std::string one_line(std::string text) {
  for (std::size_t at = text.find('\n'); at != std::string::npos; at = text.find('\n', at))
    text.replace(at, 1, "; ");
  return text;
}

bool is_troubled(const json& session) {
  const std::string state = string_field(session, "state");
  return state == "unreadable" || state == "damaged";
}

std::string note_of(const json& session) {
  if (is_troubled(session)) {
    const std::string was = string_field(session, "recorded_state");
    return one_line(string_field(session, "problem")) + (was.empty() ? "" : " (was " + was + ")");
  }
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

std::string troubled_sessions_summary(const json& reply) {
  const json& sessions = session_list(reply);
  int unreadable = 0;
  int damaged = 0;
  for (const json& session : sessions.is_array() ? sessions : json::array()) {
    unreadable += string_field(session, "state") == "unreadable" ? 1 : 0;
    damaged += string_field(session, "state") == "damaged" ? 1 : 0;
  }
  if (unreadable + damaged == 0) {
    return "";
  }
  std::string counts;
  if (unreadable > 0) {
    counts = std::to_string(unreadable) + " unreadable";
  }
  if (damaged > 0) {
    counts += (counts.empty() ? "" : ", ") + std::to_string(damaged) + " damaged";
  }
  return counts +
         " (see NOTE): restore their files from a backup, or delete them with "
         "DELETE /sessions/ID";
}

int run_sessions(DaemonClient& daemon, bool as_json, std::ostream& out, std::ostream& errors) {
  try {
    const json sessions = daemon.get("/sessions");
    out << (as_json ? sessions.dump(2) + "\n" : format_sessions(sessions));
    // Listed in full, but not "all is well": like ls or du when they could
    // not read everything, a script (a nightly backup check) sees it in the
    // exit status, apart from 1 (the daemon did not answer).
    const std::string trouble = troubled_sessions_summary(sessions);
    if (!trouble.empty()) {
      errors << "horizon: " << trouble << "\n";
      return kExitRecordsDamaged;
    }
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
