#pragma once

// Helpers of Daemon's assembly (daemon.cpp), apart so each stays small.

#include <memory>
#include <string>

#include "horizon/config/rig_config.hpp"
#include "horizon/daemon/api/http_server.hpp"
#include "horizon/daemon/api/routes.hpp"
#include "horizon/daemon/app/daemon.hpp"
#include "horizon/daemon/lamp_ledger.hpp"
#include "horizon/daemon/sequencer.hpp"
#include "horizon/drivers/registry.hpp"

namespace horizon::daemon::app_detail {

// The token of api.token_file ("" when none is configured), checked as
// read_token_file (token_file.hpp) says.
std::string read_token(const config::RigConfig& rig, const std::string& source);

api::HttpSettings http_settings(const config::RigConfig& rig, const DaemonOptions& options);

LampLedgerParams ledger_params(const config::RigConfig& rig);

// The sim bench behind the backends, when both relays and camera are the sim's.
std::optional<api::SimControls> sim_controls(const drivers::RigBackends& backends);

// Puts the white reference, the checkerboard or the scene on the sim bench
// when the operator answers the prompt that asks for it.
TargetPlacer sim_placer(std::shared_ptr<sim::SimBench> bench);

// "capturing: target image under lamp NE (3/9)", "idle", for STATUS=.
std::string status_line(const SequencerStatus& status);

}  // namespace horizon::daemon::app_detail
