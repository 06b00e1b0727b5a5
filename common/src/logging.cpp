#include "horizon/common/logging.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <array>
#include <stdexcept>
#include <utility>

namespace horizon {
namespace {

constexpr std::array<std::pair<std::string_view, spdlog::level::level_enum>, 7> kLevels{{
    {"trace", spdlog::level::trace},
    {"debug", spdlog::level::debug},
    {"info", spdlog::level::info},
    {"warn", spdlog::level::warn},
    {"error", spdlog::level::err},
    {"critical", spdlog::level::critical},
    {"off", spdlog::level::off},
}};

spdlog::level::level_enum level_or_throw(std::string_view name) {
  auto level = parse_log_level(name);
  if (!level) {
    throw std::invalid_argument("unknown log level '" + std::string(name) +
                                "' (expected trace, debug, info, warn, error, critical or off)");
  }
  return static_cast<spdlog::level::level_enum>(*level);
}

}  // namespace

std::optional<int> parse_log_level(std::string_view name) {
  for (const auto& [text, level] : kLevels) {
    if (text == name)
      return static_cast<int>(level);
  }
  return std::nullopt;
}

void setup_logging(const std::string& program, std::string_view level) {
  spdlog::drop(program);  // a second set-up (tests) replaces the first
  auto logger = spdlog::stderr_color_mt(program);
  logger->set_pattern("%Y-%m-%dT%H:%M:%S.%eZ %n %^%l%$: %v", spdlog::pattern_time_type::utc);
  logger->set_level(level_or_throw(level));
  spdlog::set_default_logger(std::move(logger));
}

void set_log_level(std::string_view level) {
  spdlog::set_level(level_or_throw(level));
}

}  // namespace horizon
