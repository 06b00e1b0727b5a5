// Lamp bookkeeping: lamp-hours across restarts, rated-life warnings, and the
// duty-cycle budget that lets a bulb cool between long exposures.

#include "horizon/daemon/lamp_ledger.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>

namespace horizon::daemon {
namespace {

using namespace std::chrono_literals;
using Clock = LampLedger::Clock;

class LampLedgerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = std::filesystem::temp_directory_path() /
              ("horizon-ledger-" + std::to_string(::getpid()) + "-" +
               ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(folder_);
  }
  void TearDown() override { std::filesystem::remove_all(folder_); }
  std::filesystem::path file() const { return folder_ / "lamps.json"; }
  LampLedger ledger(LampLedgerParams params = {}) const {
    return LampLedger(file(), {"N", "NE", "E"}, params);
  }

  std::filesystem::path folder_;
};

TEST_F(LampLedgerTest, AccumulatesOnTimeAcrossRestarts) {
  const Clock::time_point t0 = Clock::now();
  {
    LampLedger first = ledger();
    first.record("NE", t0, t0 + 1500ms);
    first.record("NE", t0 + 10s, t0 + 10s + 500ms);
  }
  const LampLedger second = ledger();
  EXPECT_NEAR(second.usage("NE").on_seconds, 2.0, 1e-9);
  EXPECT_EQ(second.usage("NE").switch_ons, 2U);
  EXPECT_EQ(second.usage("N").switch_ons, 0U);
  EXPECT_TRUE(second.warnings().empty());
}

TEST_F(LampLedgerTest, WarnsPastTheRatedLife) {
  LampLedgerParams params;
  params.bulb_life_hours = 1.0 / 3600.0;  // one second
  LampLedger lamps = ledger(params);
  const Clock::time_point t0 = Clock::now();
  lamps.record("E", t0, t0 + 2s);
  EXPECT_TRUE(lamps.usage("E").past_rated_life);
  ASSERT_EQ(lamps.warnings().size(), 1U);
  EXPECT_NE(lamps.warnings()[0].find("lamp E"), std::string::npos);
  EXPECT_NE(lamps.warnings()[0].find("replace the bulb"), std::string::npos);
}

TEST_F(LampLedgerTest, ADamagedFileIsAnErrorNotAReset) {
  {
    std::ofstream out(file());
    out << "{\"format\": \"horizon-lamps/1\", \"lamps\": {\"N\": {\"on_sec";
  }
  try {
    ledger();
    FAIL() << "a damaged ledger was accepted";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find(file().string()), std::string::npos);
  }
}

TEST_F(LampLedgerTest, UnknownLampIsRefused) {
  LampLedger lamps = ledger();
  EXPECT_THROW(lamps.record("SW", Clock::now(), Clock::now()), std::out_of_range);
}

TEST_F(LampLedgerTest, DutyCycleMakesALampCoolBeforeTheNextLongExposure) {
  LampLedgerParams params;
  params.max_duty_cycle = 0.5;
  params.duty_window = 10s;  // at most 5 s on in any 10 s
  LampLedger lamps = ledger(params);
  const Clock::time_point t0 = Clock::now();
  lamps.record("N", t0, t0 + 4s);
  const Clock::time_point now = t0 + 4s;
  // 1 s more fits at once: 4 s + 1 s within the window.
  EXPECT_EQ(lamps.cooling_wait("N", 1s, now), 0ms);
  // 3 s more: the 10 s window ending with the new period may hold only 2 s of
  // the old one, so it must start at t0 + 2 s and end at t0 + 12 s: the new
  // period runs from t0 + 9 s, a wait of 5 s.
  const auto wait = lamps.cooling_wait("N", 3s, now);
  EXPECT_NEAR(static_cast<double>(wait.count()), 5000.0, 1.0);
  // Other lamps are not held back by N's heat.
  EXPECT_EQ(lamps.cooling_wait("NE", 3s, now), 0ms);
}

TEST_F(LampLedgerTest, APeriodLongerThanTheBudgetWaitsAWholeWindow) {
  LampLedgerParams params;
  params.max_duty_cycle = 0.5;
  params.duty_window = 10s;
  LampLedger lamps = ledger(params);
  const Clock::time_point t0 = Clock::now();
  lamps.record("N", t0, t0 + 1s);
  const auto wait = lamps.cooling_wait("N", 6s, t0 + 1s);
  EXPECT_NEAR(static_cast<double>(wait.count()), 10000.0, 1.0);
  EXPECT_EQ(lamps.cooling_wait("E", 6s, t0 + 1s), 0ms) << "a cold lamp need not wait";
}

}  // namespace
}  // namespace horizon::daemon
