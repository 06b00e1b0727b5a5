// libFuzzer target: the rig config loader (horizon check-config, horizond at
// start, horizond --all-off) on any text. Its documented refusal is a
// ConfigError naming at least one issue; anything else (another exception, a
// crash, a sanitizer report, a hang) is a finding.

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "horizon/config/load.hpp"
#include "horizon/config/summary.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const horizon::config::RigConfig rig = horizon::config::parse_rig_config(text, "fuzz.json");
    // What check-config prints for a valid file.
    if (horizon::config::summarize(rig).empty())
      std::abort();
  } catch (const horizon::config::ConfigError& error) {
    // A refusal must say what is wrong.
    if (error.issues().empty() || error.issues().front().message.empty())
      std::abort();
  }
  return 0;
}
