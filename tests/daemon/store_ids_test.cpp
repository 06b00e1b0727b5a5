#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "horizon/daemon/store/ids.hpp"
#include "horizon/daemon/store/store_error.hpp"
#include "store_fixtures.hpp"

namespace horizon::daemon {
namespace {

using ::testing::HasSubstr;
using ::testing::Optional;

TEST(StoreIds, AcceptsTheSessionIdsTheStoreMakes) {
  EXPECT_TRUE(valid_id("2026-12-14T103107-small-objects"));
  EXPECT_TRUE(valid_id("a"));
  EXPECT_TRUE(valid_id("v1.2_run-3"));
  EXPECT_TRUE(valid_id(std::string(kMaxIdLength, 'x')));
}

TEST(StoreIds, RefusesPathTraversalAndOddNames) {
  EXPECT_THAT(id_problem("../x"), Optional(HasSubstr("letters, digits")));
  EXPECT_THAT(id_problem("a/b"), Optional(HasSubstr("letters, digits")));
  EXPECT_THAT(id_problem(".."), Optional(HasSubstr("must not start with '.'")));
  EXPECT_THAT(id_problem("a..b"), Optional(HasSubstr("\"..\"")));
  EXPECT_THAT(id_problem(".new-x"), Optional(HasSubstr("must not start with '.'")));
  EXPECT_THAT(id_problem(""), Optional(HasSubstr("empty")));
  EXPECT_THAT(id_problem(std::string(kMaxIdLength + 1, 'x')),
              Optional(HasSubstr("129 characters long; at most 128")));
  EXPECT_FALSE(valid_id("a b"));
  EXPECT_FALSE(valid_id("a\\b"));
  EXPECT_FALSE(valid_id(std::string("a\0b", 3)));
  EXPECT_FALSE(valid_id("caf\xc3\xa9"));
}

TEST(StoreIds, RequireValidIdThrowsTheInvalidIdCode) {
  try {
    require_valid_id("../etc", "session");
    FAIL() << "accepted ../etc";
  } catch (const StoreError& error) {
    EXPECT_EQ(error.code(), StoreErrorCode::InvalidId);
    EXPECT_EQ(code_name(error.code()), "invalid_id");
    EXPECT_THAT(error.what(), HasSubstr("\"../etc\" is not a valid session id"));
  }
}

TEST(StoreIds, MakesIdsFromTheUtcTimeAndAName) {
  const testing::Fakes fakes;
  EXPECT_EQ(make_id(fakes.now, "small-objects"), "2026-12-14T103107-small-objects");
  EXPECT_EQ(make_id(fakes.now, ""), "2026-12-14T103107");
  EXPECT_THROW(make_id(fakes.now, "../../etc"), StoreError);
}

TEST(StoreIds, IsoTimesRoundTrip) {
  const testing::Fakes fakes;
  EXPECT_EQ(iso_utc(fakes.now), "2026-12-14T10:31:07Z");
  EXPECT_EQ(parse_iso_utc("2026-12-14T10:31:07Z"), fakes.now);
  EXPECT_EQ(parse_iso_utc("2026-12-14T10:31:07.250Z"), fakes.now);
  EXPECT_EQ(parse_iso_utc("2026-12-14 10:31:07"), std::nullopt);
  EXPECT_EQ(parse_iso_utc("2026-12-14T10:31:07.123456789Z"), fakes.now);
}

// std::regex matches by recursion, a few frames per character: a calibration
// whose "created" has a fraction of 100,000 digits overflowed the stack.
TEST(StoreIds, AFractionOfAHundredThousandDigitsIsNoTime) {
  EXPECT_EQ(parse_iso_utc("2026-12-14T10:31:07." + std::string(100000, '2') + "Z"), std::nullopt);
}

}  // namespace
}  // namespace horizon::daemon
