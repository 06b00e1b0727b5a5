#include "horizon/common/logging.hpp"

#include <gtest/gtest.h>
#include <spdlog/spdlog.h>

#include <stdexcept>

#include "horizon/common/version.hpp"

namespace horizon {
namespace {

TEST(Logging, ParsesEveryLevelName) {
  EXPECT_EQ(parse_log_level("trace"), static_cast<int>(spdlog::level::trace));
  EXPECT_EQ(parse_log_level("debug"), static_cast<int>(spdlog::level::debug));
  EXPECT_EQ(parse_log_level("info"), static_cast<int>(spdlog::level::info));
  EXPECT_EQ(parse_log_level("warn"), static_cast<int>(spdlog::level::warn));
  EXPECT_EQ(parse_log_level("error"), static_cast<int>(spdlog::level::err));
  EXPECT_EQ(parse_log_level("critical"), static_cast<int>(spdlog::level::critical));
  EXPECT_EQ(parse_log_level("off"), static_cast<int>(spdlog::level::off));
}

TEST(Logging, RejectsUnknownLevelNames) {
  EXPECT_FALSE(parse_log_level("verbose"));
  EXPECT_FALSE(parse_log_level("INFO"));
  EXPECT_FALSE(parse_log_level(""));
}

TEST(Logging, SetupInstallsTheDefaultLoggerAtTheGivenLevel) {
  setup_logging("horizon-test", "debug");
  EXPECT_EQ(spdlog::default_logger()->name(), "horizon-test");
  EXPECT_EQ(spdlog::default_logger()->level(), spdlog::level::debug);
  set_log_level("error");
  EXPECT_EQ(spdlog::default_logger()->level(), spdlog::level::err);
}

TEST(Logging, SecondSetupReplacesTheFirst) {
  setup_logging("horizon-test", "info");
  setup_logging("horizon-test", "warn");
  EXPECT_EQ(spdlog::default_logger()->level(), spdlog::level::warn);
}

TEST(Logging, UnknownLevelThrowsNamingIt) {
  try {
    setup_logging("horizon-test", "loud");
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& error) {
    EXPECT_STREQ(error.what(),
                 "unknown log level 'loud' (expected trace, debug, info, warn, error, critical "
                 "or off)");
  }
}

TEST(Version, MatchesTheCMakeProjectVersion) {
  EXPECT_EQ(version(), HORIZON_EXPECTED_VERSION);
}

}  // namespace
}  // namespace horizon
