#include <array>
#include <string_view>

#include "object_reader.hpp"
#include "sections.hpp"

namespace horizon::config {
namespace {

constexpr std::array<std::string_view, 3> kInputBackends{"none", "sim", "gpio"};
constexpr std::array<std::string_view, 1> kInputBackendsWithBlocks{"gpio"};
// Longer than this and a press feels lost; mechanical buttons bounce for < 20 ms.
constexpr int kMaxDebounceMs = 1000;

void read_interlock(ObjectReader& in, bool continue_valid, GpioOperatorInput& gpio) {
  unsigned line = 0;
  if (in.optional("interlock_line", line, gpio_offset())) {
    gpio.interlock_line = line;
    if (continue_valid && line == gpio.continue_line)
      in.issues().add(in.path_of("interlock_line"),
                      "line " + std::to_string(line) + " is also the continue_line");
  }
  const bool polarity_given = in.optional("interlock_active_low", gpio.interlock_active_low);
  if (polarity_given && !in.has("interlock_line"))
    in.issues().add(in.path_of("interlock_active_low"),
                    "has no effect without interlock_line (add the line, or remove this key)");
}

GpioOperatorInput read_gpio_input(const Json& block, const std::string& path, Issues& issues) {
  GpioOperatorInput gpio;
  ObjectReader in(block, path, issues);
  in.required("chip", gpio.chip, non_empty());
  const bool continue_valid = in.required("continue_line", gpio.continue_line, gpio_offset());
  in.optional("continue_active_low", gpio.continue_active_low);
  read_interlock(in, continue_valid, gpio);
  in.optional("debounce_ms", gpio.debounce_ms, between(0, kMaxDebounceMs));
  in.reject_unknown_keys();
  return gpio;
}

}  // namespace

OperatorInputConfig read_operator_input(const Json& value, const std::string& path,
                                        Issues& issues) {
  OperatorInputConfig input;
  ObjectReader in(value, path, issues);
  const BackendChoice choice = read_backend(in, kInputBackends, kInputBackendsWithBlocks, "none");
  input.backend = choice.name.empty() ? "none" : choice.name;
  if (choice.name == "gpio") {
    if (choice.block != nullptr)
      input.gpio = read_gpio_input(*choice.block, choice.block_path, issues);
    else
      issues.add(choice.block_path, "missing required key");
  }
  in.reject_unknown_keys();
  return input;
}

}  // namespace horizon::config
