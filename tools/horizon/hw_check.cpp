// horizon hw-check --config RIG.json: opens the rig's devices, switches each
// lamp on in turn through the lamp guard, and prints a verdict per lamp.

#include "horizon/tools/hw_check.hpp"

#include <iostream>
#include <memory>
#include <sstream>

#include "commands.hpp"
#include "horizon/config/load.hpp"
#include "horizon/drivers/lamp_guard.hpp"
#include "horizon/drivers/registry.hpp"

namespace horizon::cli {

namespace {

struct HwCheckCommand {
  std::string config;
  std::string sim_size;  // WxH; empty: the config's
};

std::optional<std::pair<int, int>> parse_size(const std::string& text) {
  int width = 0;
  int height = 0;
  char x = 0;
  std::istringstream in(text);
  if (!(in >> width >> x >> height) || x != 'x' || width < 16 || height < 16 || !in.eof()) {
    return std::nullopt;
  }
  return std::pair{width, height};
}

// --sim-size changes the config itself, so the camera is configured at that size.
void apply_sim_size(config::RigConfig& rig, const std::string& size) {
  auto* sim = std::get_if<config::SimCamera>(&rig.camera.params);
  if (size.empty() || sim == nullptr) {
    if (!size.empty()) {
      std::cerr << "hw-check: --sim-size ignored: the rig's camera is '" << rig.camera.backend
                << "'\n";
    }
    return;
  }
  const auto parsed = parse_size(size);
  sim->width = parsed->first;
  sim->height = parsed->second;
}

bool all_ok(const tools::HwCheckReport& report) {
  for (const tools::LampCheck& lamp : report.lamps) {
    if (lamp.verdict != tools::LampVerdict::Ok) {
      return false;
    }
  }
  return true;
}

int run_hw_check(const HwCheckCommand& command) {
  config::RigConfig rig = config::load_rig_config(command.config);
  apply_sim_size(rig, command.sim_size);
  // A missing device stops here: StartupError names it and the config path.
  drivers::RigBackends backends = drivers::open_rig_backends(rig, command.config);
  drivers::LampGuard guard(std::move(backends.relays), drivers::lamp_guard_settings(rig),
                           drivers::interlock_of(backends.operator_input.get()));
  const tools::HwCheckRig devices{guard, *backends.camera, backends.operator_input.get()};
  const tools::HwCheckReport report = tools::run_hw_check(
      devices, rig, tools::hw_check_options(rig),
      [](const std::string& step) { std::cerr << "hw-check: " << step << "\n"; });
  std::cout << "rig \"" << rig.name << "\" (" << command.config << ")\n"
            << tools::format_hw_check(report);
  return all_ok(report) ? kExitOk : kExitFailure;
}

}  // namespace

void add_hw_check_command(CLI::App& app, Action& run) {
  auto command = std::make_shared<HwCheckCommand>();
  CLI::App* hw_check = app.add_subcommand(
      "hw-check",
      "Check a bench's hardware: open every device of the rig config, capture a dark frame and "
      "one frame under each lamp in turn, and print a verdict per lamp (ok, dead lamp, saturated, "
      "too dark with a suggested exposure). Exits 0 when every lamp is ok, 1 when one is not or a "
      "device fails, 2 for an invalid config.");
  hw_check->add_option("--config", command->config, "the rig config, e.g. config/rig.sim.json")
      ->required();
  hw_check
      ->add_option("--sim-size", command->sim_size,
                   "image size WxH of a sim camera (default: the config's), for quick checks")
      ->check([](const std::string& text) {
        return parse_size(text) ? "" : "expected WxH of at least 16x16, got '" + text + "'";
      });
  hw_check->callback([command, &run] { run = [command] { return run_hw_check(*command); }; });
}

}  // namespace horizon::cli
