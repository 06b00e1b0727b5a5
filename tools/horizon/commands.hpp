#pragma once

#include <CLI/CLI.hpp>
#include <functional>

namespace horizon::cli {

// Exit statuses shared by every subcommand.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;    // the work failed (bad session, capture fault, ...)
inline constexpr int kExitBadConfig = 2;  // the rig config or the command line is invalid

// Each subcommand registers itself on the app and sets `run` to its action
// when it is selected; main() calls it after parsing.
using Action = std::function<int()>;

// `horizon check-config FILE`: validate a rig configuration.
void add_check_config_command(CLI::App& app, Action& run);

// `horizon inspect FOLDER [--json]`: check and summarise a session or maps folder.
void add_inspect_command(CLI::App& app, Action& run);

// `horizon import IMAGES_DIR --lights FILE --out SESSION ...`: make a session
// folder of an existing dome capture (docs/formats.md, "Importing a dome capture").
void add_import_command(CLI::App& app, Action& run);

// `horizon process SESSION --out DIR`: run the pipeline offline.
void add_process_command(CLI::App& app, Action& run);

// `horizon relight MAPS (--azimuth DEG --elevation DEG | --position X,Y,Z) -o OUT.png`:
// render a maps folder under a new light, with its cast shadows.
void add_relight_command(CLI::App& app, Action& run);

// `horizon synth --scene NAME --out DIR ...`: render a session on the simulated
// bench, with its ground truth in DIR/ground-truth/.
void add_synth_command(CLI::App& app, Action& run);

// `horizon eval --scene NAME --report OUT.json`: synth, process and compare in
// memory; print the cast-shadow table and write the report.
void add_eval_command(CLI::App& app, Action& run);

// `horizon hw-check --config RIG.json`: open the rig's devices, light each lamp
// in turn and print a verdict per lamp (tools/lib hw_check.hpp).
void add_hw_check_command(CLI::App& app, Action& run);

// The commands that drive horizond (client_commands.cpp, docs/api.md):
// `horizon calibrate|capture [--name N] [--yes]`, `resume ID [--yes]`, `cancel`,
// `status [--json]` and `sessions [--json]`, each with --url and --token-file.
void add_client_commands(CLI::App& app, Action& run);

}  // namespace horizon::cli
