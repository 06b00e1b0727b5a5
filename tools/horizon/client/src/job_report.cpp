#include "job_report.hpp"

#include <algorithm>
#include <cmath>

#include "json_fields.hpp"

namespace horizon::client {
namespace {

using nlohmann::json;

void report_complete(DaemonClient& daemon, const JobEnd& end, std::ostream& out) {
  const std::string& url = daemon.endpoint().url;
  if (end.kind == JobKind::Calibration) {
    out << "calibration " << end.id << " complete: new captures use it\n"
        << "  " << url << "/calibrations/" << end.id << "\n";
    return;
  }
  // The folder is worth printing when the daemon says where it is (same machine).
  std::string folder;
  try {
    const json session = daemon.get("/sessions/" + end.id);
    for (const char* key : {"folder", "path", "dir"}) {
      if (folder.empty())
        folder = string_field(session, key);
    }
  } catch (const ClientError&) {
    // The URLs below still say where the maps are.
  }
  out << "session " << end.id << " complete\n";
  if (!folder.empty()) {
    out << "  session: " << folder << "\n"
        << "  maps:    " << folder << "/maps\n"
        << "  preview: " << folder << "/maps/preview.png\n";
  }
  out << "  maps.json: " << url << "/sessions/" << end.id << "/maps/maps.json\n"
      << "  preview:   " << url << "/sessions/" << end.id << "/preview.png\n";
}

}  // namespace

int report_job_end(DaemonClient& daemon, const JobEnd& end, std::ostream& out,
                   std::ostream& errors) {
  if (end.state == "complete") {
    report_complete(daemon, end, out);
    return kJobComplete;
  }
  std::string why = string_field(end.failure, "message");
  const std::string code = string_field(end.failure, "code");
  if (!code.empty())
    why += (why.empty() ? "" : " ") + std::string("(") + code + ")";
  const char* kind = job_kind_name(end.kind);
  if (end.state == "interrupted") {
    errors << "horizon: " << kind << " " << end.id << " was interrupted"
           << (why.empty() ? "" : ": " + why) << "; finish it with `horizon resume " << end.id
           << "`\n";
  } else {
    errors << "horizon: " << kind << " " << end.id << " "
           << (end.state.empty() ? "failed" : end.state) << (why.empty() ? "" : ": " + why) << "\n";
  }
  return kJobFailed;
}

const char* job_kind_name(JobKind kind) {
  switch (kind) {
    case JobKind::Calibration:
      return "calibration";
    case JobKind::Capture:
      return "capture";
    case JobKind::Resume:
      return "resume";
  }
  return "job";
}

void PlainDisplay::progress(const std::string& step, double fraction) {
  if (step == last_step_)
    return;
  last_step_ = step;
  out_ << "  " << step << " (" << std::lround(std::clamp(fraction, 0.0, 1.0) * 100.0) << "%)\n";
}

void PlainDisplay::line(const std::string& text) {
  if (!text.empty())
    out_ << text << "\n";
}

}  // namespace horizon::client
