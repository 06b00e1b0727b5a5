// A stand-in daemon for the integration test of the lamp guardian against a
// death by std::terminate (an exception nobody catches), which horizond
// itself offers no way to cause: it starts the real guardian (`horizond
// --guardian`) as horizond does, switches lamp S on through the sim board,
// says so, and once a line arrives on its stdin throws on a thread of its own.
//   horizon_guardian_host HORIZOND RIG.json STATE_FILE

#include <iostream>
#include <stdexcept>
#include <string>
#include <thread>

#include "horizon/daemon/all_off/guardian.hpp"
#include "horizon/sim/sim_relay_bank.hpp"

int main(int argc, char** argv) {
  if (argc != 4) {
    std::cerr << "usage: horizon_guardian_host HORIZOND RIG.json STATE_FILE\n";
    return 2;
  }
  const std::unique_ptr<horizon::daemon::Guardian> guardian = horizon::daemon::Guardian::start(
      argv[1], {"horizond", "--guardian", "--config", argv[2], "--log-level", "warn"});
  horizon::sim::SimRelayBank board({8, argv[3], {}});
  board.set(4, true);
  std::cout << "lamp S on; guardian pid " << guardian->pid() << std::endl;
  std::string line;
  std::getline(std::cin, line);
  std::thread([] { throw std::runtime_error("an exception nobody catches"); }).join();
  return 0;
}
