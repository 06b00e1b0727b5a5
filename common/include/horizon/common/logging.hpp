#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace horizon {

// Parses "trace", "debug", "info", "warn", "error", "critical" or "off".
// Returns nullopt for anything else so callers can report the bad value.
std::optional<int> parse_log_level(std::string_view name);

// The one logger set-up for every horizon binary: a coloured stderr sink,
// timestamps in UTC with milliseconds, the binary's name as logger name.
// Throws std::invalid_argument on an unknown level name.
void setup_logging(const std::string& program, std::string_view level = "info");

// Changes the level after set-up (e.g. from the rig config once it is read).
void set_log_level(std::string_view level);

}  // namespace horizon
