// The commands that drive horizond (docs/api.md): calibrate, capture, resume
// and cancel a job; status and sessions. Their logic is horizon_client's
// (tools/horizon/client); this file is the command line and the terminal.

#include <iostream>
#include <memory>

#include "client_terminal.hpp"
#include "commands.hpp"
#include "horizon/client/info.hpp"

namespace horizon::cli {
namespace {

struct JobCommandOptions {
  DaemonOptions daemon;
  client::JobRequest request;
  bool yes = false;
};

int run_job_command(const JobCommandOptions& options) {
  client::DaemonClient daemon(options.daemon.endpoint());
  InterruptGuard guard;
  BarDisplay display(client::job_kind_name(options.request.kind));
  StdinConsole console;
  client::JobOptions job_options;
  job_options.assume_yes = options.yes;
  return client::run_job(daemon, options.request, job_options, display, console, std::cout,
                         std::cerr, guard.interrupted());
}

void add_job_command(CLI::App& app, Action& run, client::JobKind kind, const std::string& name,
                     const std::string& description) {
  auto options = std::make_shared<JobCommandOptions>();
  options->request.kind = kind;
  CLI::App* command = app.add_subcommand(name, description);
  if (kind == client::JobKind::Resume) {
    command->add_option("ID", options->request.session_id, "the interrupted or failed session")
        ->required();
  } else {
    command->add_option("--name", options->request.name,
                        "a name for the id (letters, digits, . _ -), e.g. small-objects");
  }
  command->add_flag("--yes,-y", options->yes,
                    "answer every operator prompt at once (scripted runs, the sim bench)");
  options->daemon.add_to(*command);
  command->callback([&run, options] { run = [options] { return run_job_command(*options); }; });
}

template <typename Body>
void add_query_command(CLI::App& app, Action& run, const std::string& name,
                       const std::string& description, bool has_json, Body body) {
  struct Options {
    DaemonOptions daemon;
    bool json = false;
  };
  auto options = std::make_shared<Options>();
  CLI::App* command = app.add_subcommand(name, description);
  if (has_json)
    command->add_flag("--json", options->json, "print the daemon's JSON as it is");
  options->daemon.add_to(*command);
  command->callback([&run, options, body] {
    run = [options, body] {
      client::DaemonClient daemon(options->daemon.endpoint());
      return body(daemon, options->json);
    };
  });
}

}  // namespace

void add_client_commands(CLI::App& app, Action& run) {
  add_job_command(app, run, client::JobKind::Calibration, "calibrate",
                  "Calibrate the rig through horizond: white reference and dark frame under every "
                  "lamp, then the checkerboard; new captures use the set");
  add_job_command(app, run, client::JobKind::Capture, "capture",
                  "Capture a session through horizond (a dark frame and the target under every "
                  "lamp), then its maps and a relit preview");
  add_job_command(app, run, client::JobKind::Resume, "resume",
                  "Finish an interrupted or failed session: capture only its missing images");
  add_query_command(app, run, "cancel", "Cancel horizond's running job; every lamp goes off", false,
                    [](client::DaemonClient& daemon, bool) {
                      return client::run_cancel(daemon, std::cout, std::cerr);
                    });
  add_query_command(app, run, "status",
                    "Show horizond's state, step, prompt, lamps and lamp-hours, calibration age "
                    "and warnings",
                    true, [](client::DaemonClient& daemon, bool as_json) {
                      return client::run_status(daemon, as_json, std::cout, std::cerr);
                    });
  add_query_command(app, run, "sessions",
                    "List horizond's sessions, newest first (exit status 2 when one is "
                    "unreadable or damaged)",
                    true, [](client::DaemonClient& daemon, bool as_json) {
                      return client::run_sessions(daemon, as_json, std::cout, std::cerr);
                    });
}

}  // namespace horizon::cli
