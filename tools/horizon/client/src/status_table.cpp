#include <cmath>
#include <iomanip>
#include <sstream>

#include "horizon/client/info.hpp"
#include "json_fields.hpp"

namespace horizon::client {
namespace {

using nlohmann::json;

const json& member(const json& object, const char* key) {
  static const json null;
  if (!object.is_object())
    return null;
  const auto it = object.find(key);
  return it == object.end() ? null : *it;
}

void row(std::ostream& out, const std::string& label, const std::string& value) {
  if (!value.empty())
    out << std::left << std::setw(13) << (label + ":") << value << "\n";
}

std::string failure_text(const json& failure) {
  std::string text = string_field(failure, "message");
  const std::string code = string_field(failure, "code");
  if (!code.empty())
    text += (text.empty() ? "" : " ") + ("(" + code + ")");
  return text;
}

std::string job_text(const json& status) {
  std::string job = string_field(status, "job");
  std::string id = string_field(status, "job_id");
  if (id.empty())
    id = string_field(status, "id");
  if (job.empty() && id.empty())
    return "";
  return job + (job.empty() || id.empty() ? "" : " ") + id;
}

std::string step_text(const json& status) {
  std::ostringstream text;
  text << string_field(status, "step");
  const auto done = number_field(status, "images_done");
  const auto total = number_field(status, "images_total");
  if (total && *total > 0) {
    text << (text.tellp() > 0 ? ", " : "") << std::lround(done.value_or(0)) << "/"
         << std::lround(*total) << " images";
  }
  if (const auto fraction = number_field(status, "fraction"); fraction && text.tellp() > 0) {
    text << ", " << std::lround(*fraction * 100.0) << "% of the job";
  }
  return text.str();
}

std::string prompt_text(const json& prompt) {
  if (!prompt.is_object())
    return "";
  std::string text = string_field(prompt, "message");
  const std::string id = string_field(prompt, "id");
  if (!id.empty())
    text += " [prompt " + id + "; answer with Enter in `horizon capture` or the button]";
  return text;
}

std::string last_job_text(const json& last) {
  if (!last.is_object())
    return "";
  std::string text = string_field(last, "kind");
  if (text.empty())
    text = string_field(last, "job");
  text += " " + string_field(last, "id") + " " + string_field(last, "state");
  const std::string why = failure_text(member(last, "failure"));
  return why.empty() ? text : text + ": " + why;
}

std::string calibration_text(const json& calibration) {
  if (!calibration.is_object())
    return "none: run `horizon calibrate` before a capture";
  std::string text = string_field(calibration, "id");
  if (const auto age = number_field(calibration, "age_s"))
    text += ", " + format_age(*age) + " old";
  const json& warning = member(calibration, "warning");
  if (warning.is_string() && !warning.get<std::string>().empty()) {
    text += " (" + warning.get<std::string>() + ")";
  } else if (warning.is_boolean() && warning.get<bool>()) {
    text += " (past its age: redo it with `horizon calibrate`)";
  }
  return text;
}

void lamp_table(std::ostream& out, const json& lamps) {
  if (!lamps.is_array() || lamps.empty())
    return;
  out << "lamps:\n"
      << "  " << std::left << std::setw(6) << "LAMP" << std::setw(9) << "CHANNEL" << std::setw(7)
      << "STATE" << std::right << std::setw(11) << "LAMP-HOURS" << std::setw(12) << "SWITCH-ONS"
      << "\n";
  for (const json& lamp : lamps) {
    const auto on = bool_field(lamp, "on");
    std::ostringstream hours;
    if (const auto value = number_field(lamp, "on_hours")) {
      hours << std::fixed << std::setprecision(2) << *value;
    }
    out << "  " << std::left << std::setw(6) << string_field(lamp, "name") << std::setw(9)
        << string_field(lamp, "channel") << std::setw(7) << (on ? (*on ? "ON" : "off") : "?")
        << std::right << std::setw(11) << hours.str() << std::setw(12)
        << string_field(lamp, "switch_ons");
    if (bool_field(lamp, "past_rated_life").value_or(false))
      out << "  past its rated life: replace the bulb";
    out << "\n";
  }
}

void warning_list(std::ostream& out, const json& warnings) {
  if (!warnings.is_array() || warnings.empty())
    return;
  out << "warnings:\n";
  for (const json& warning : warnings) {
    const std::string text =
        warning.is_string() ? warning.get<std::string>() : string_field(warning, "message");
    out << "  - " << text << "\n";
  }
}

}  // namespace

std::string format_age(double seconds) {
  const long s = std::lround(std::max(seconds, 0.0));
  std::ostringstream text;
  if (s < 60) {
    text << s << " s";
  } else if (s < 3600) {
    text << s / 60 << " min";
  } else if (s < 86400) {
    text << s / 3600 << " h " << (s % 3600) / 60 << " min";
  } else {
    text << s / 86400 << (s / 86400 == 1 ? " day " : " days ") << (s % 86400) / 3600 << " h";
  }
  return text.str();
}

std::string format_status(const json& status) {
  std::ostringstream out;
  // horizond nests the sequencer's own status under "sequencer".
  const json& sequencer =
      member(status, "sequencer").is_object() ? member(status, "sequencer") : status;
  std::string state = string_field(sequencer, "state");
  const std::string job = job_text(sequencer);
  if (!job.empty())
    state += " (" + job + ")";
  std::string daemon = string_field(status, "version");
  if (const std::string rig = string_field(status, "rig"); !rig.empty())
    daemon += (daemon.empty() ? "" : ", ") + ("rig: " + rig);
  row(out, "horizond", daemon);
  row(out, "state", state);
  row(out, "lamp", string_field(sequencer, "lamp"));
  row(out, "step", step_text(sequencer));
  row(out, "prompt", prompt_text(member(sequencer, "prompt")));
  row(out, "last job", last_job_text(member(sequencer, "last_job")));
  if (status.is_object() && status.contains("calibration")) {
    row(out, "calibration", calibration_text(member(status, "calibration")));
  }
  lamp_table(out, member(status, "lamps"));
  warning_list(out, member(status, "warnings"));
  return out.str();
}

}  // namespace horizon::client
