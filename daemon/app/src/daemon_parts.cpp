#include "daemon_parts.hpp"

#include "horizon/daemon/app/token_file.hpp"
#include "horizon/sim/bench.hpp"
#include "horizon/sim/sim_camera.hpp"
#include "horizon/sim/sim_relay_bank.hpp"

namespace horizon::daemon::app_detail {

std::string read_token(const config::RigConfig& rig, const std::string& source) {
  return rig.api.token_file.empty() ? "" : read_token_file(rig.api.token_file, source);
}

api::HttpSettings http_settings(const config::RigConfig& rig, const DaemonOptions& options) {
  api::HttpSettings settings;
  settings.listen_address = options.listen_address.value_or(rig.api.listen_address);
  settings.port = options.port.value_or(rig.api.port);
  settings.token = read_token(rig, options.source);
  settings.host_names = rig.api.host_names;
  return settings;
}

LampLedgerParams ledger_params(const config::RigConfig& rig) {
  LampLedgerParams params;
  params.bulb_life_hours = rig.capture.bulb_life_h;
  params.max_duty_cycle = rig.capture.max_duty_cycle;
  params.duty_window = std::chrono::seconds(rig.capture.duty_window_s);
  return params;
}

std::optional<api::SimControls> sim_controls(const drivers::RigBackends& backends) {
  auto* relays = dynamic_cast<sim::SimRelayBank*>(backends.relays.get());
  auto* camera = dynamic_cast<sim::SimCamera*>(backends.camera.get());
  if (!backends.sim_bench || relays == nullptr || camera == nullptr) {
    return std::nullopt;
  }
  return api::SimControls{backends.sim_bench, relays, camera};
}

TargetPlacer sim_placer(std::shared_ptr<sim::SimBench> bench) {
  return [bench = std::move(bench)](const std::string& prompt_kind) {
    if (prompt_kind == "place_white_reference") {
      bench->place(sim::Target::WhiteReference);
    } else if (prompt_kind == "place_checkerboard") {
      bench->place(sim::Target::Checkerboard);
    } else if (prompt_kind == "place_target") {
      bench->place(sim::Target::Scene);
    }
  };
}

std::string status_line(const SequencerStatus& status) {
  std::string line = status.state;
  if (status.job) {
    line += std::string(" ") + job_kind_name(*status.job) + " " + status.job_id;
  }
  if (!status.step.empty()) {
    line += ": " + status.step;
  }
  if (status.images_total > 0) {
    line +=
        " (" + std::to_string(status.images_done) + "/" + std::to_string(status.images_total) + ")";
  }
  return line;
}

}  // namespace horizon::daemon::app_detail
