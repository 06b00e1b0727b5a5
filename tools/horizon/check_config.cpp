// horizon check-config FILE: validates a rig config and summarises it.

#include <iostream>
#include <memory>
#include <string>

#include "commands.hpp"
#include "horizon/config/load.hpp"
#include "horizon/config/summary.hpp"

namespace horizon::cli {

void add_check_config_command(CLI::App& app, Action& run) {
  auto file = std::make_shared<std::string>();
  CLI::App* command = app.add_subcommand(
      "check-config",
      "Validate a rig config file and summarise the bench. Exits 0 when it is valid, 2 with "
      "every problem (JSON path: reason) on stderr when it is not.");
  command->add_option("FILE", *file, "the rig config, e.g. config/rig.sim.json")->required();
  command->callback([file, &run] {
    run = [file] {
      // A ConfigError propagates to main(), which prints every issue and exits 2.
      const config::RigConfig rig = config::load_rig_config(*file);
      std::cout << *file << ": valid. " << config::summarize(rig) << "\n";
      return kExitOk;
    };
  });
}

}  // namespace horizon::cli
