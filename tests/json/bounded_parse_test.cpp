// The bounded JSON parser (horizon/json/bounded_parse.hpp): nesting up to the
// limit parses and one level more is refused, numbers beyond a double's range
// are refused, and every refusal gives the line, the column and the reason in
// plain words (issue 14, defects 4 and 5).

#include "horizon/json/bounded_parse.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <string>

namespace horizon::bounded_json {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

std::string nested_arrays(std::size_t depth, bool closed = true) {
  return std::string(depth, '[') + (closed ? std::string(depth, ']') : std::string());
}

Failure refusal_of(const std::string& text, const Limits& limits = {}) {
  const Parsed<nlohmann::json> parsed = try_parse(text, limits);
  EXPECT_FALSE(parsed.value) << "should be refused: " << text.substr(0, 80);
  return parsed.failure;
}

bool is_ascii(const std::string& text) {
  return std::all_of(text.begin(), text.end(),
                     [](char c) { return static_cast<unsigned char>(c) < 0x80; });
}

TEST(BoundedParse, NestingExactlyAtTheLimitParses) {
  const Parsed<nlohmann::json> parsed = try_parse(nested_arrays(kMaxDepth));
  ASSERT_TRUE(parsed.value) << parsed.failure.message();
  const nlohmann::json* level = &*parsed.value;
  std::size_t depth = 0;
  while (level->is_array()) {
    ++depth;
    level = level->empty() ? nullptr : &level->front();
    if (level == nullptr)
      break;
  }
  EXPECT_EQ(depth, kMaxDepth);
}

TEST(BoundedParse, OneLevelMoreIsRefusedAtItsBracket) {
  const Failure failure = refusal_of(nested_arrays(kMaxDepth + 1));
  EXPECT_EQ(failure.line, 1U);
  EXPECT_EQ(failure.column, kMaxDepth + 1);  // the 65th `[`
  EXPECT_EQ(failure.reason, "arrays and objects nested deeper than 64 levels");
  EXPECT_EQ(failure.message(),
            "invalid JSON at line 1, column 65: arrays and objects nested deeper than 64 levels");
}

TEST(BoundedParse, ObjectsAndArraysCountTogether) {
  std::string text;
  for (std::size_t level = 0; level < kMaxDepth / 2; ++level)
    text += "{\"a\": [";
  std::string closed = text + "0";
  for (std::size_t level = 0; level < kMaxDepth / 2; ++level)
    closed += "]}";
  EXPECT_TRUE(try_parse(closed).value);
  const Failure failure = refusal_of(text + "{\"deeper\": 1}");
  EXPECT_EQ(failure.column, text.size() + 1);
  EXPECT_THAT(failure.reason, HasSubstr("nested deeper than 64 levels"));
}

TEST(BoundedParse, AHundredThousandLevelsAreRefusedOpenOrClosed) {
  // What crashed check-config, horizond, inspect and process (defect 4).
  for (const bool closed : {true, false}) {
    const Failure failure = refusal_of("{\"position_mm\": " + nested_arrays(100000, closed) + "}");
    EXPECT_EQ(failure.column, 16U + kMaxDepth);  // `{` is level 1, the 64th `[` level 65
    EXPECT_THAT(failure.reason, HasSubstr("nested deeper than 64 levels"));
  }
}

TEST(BoundedParse, ALowerLimitCanBeAsked) {
  const Limits two{.max_depth = 2};
  EXPECT_TRUE(try_parse("[[1]]", two).value);
  EXPECT_EQ(refusal_of("[[[1]]]", two).reason, "arrays and objects nested deeper than 2 levels");
}

TEST(BoundedParse, TheLargestDoublesParse) {
  EXPECT_DOUBLE_EQ(parse("1e308").get<double>(), 1e308);
  EXPECT_DOUBLE_EQ(parse("-1e308").get<double>(), -1e308);
  EXPECT_DOUBLE_EQ(parse("1.7976931348623157e308").get<double>(), 1.7976931348623157e308);
  // Underflow is not an error: the nearest double is 0 or a subnormal.
  EXPECT_GE(parse("1e-400").get<double>(), 0.0);
}

TEST(BoundedParse, NumbersBeyondADoubleAreRefusedAtTheirFirstDigit) {
  // What nlohmann throws as out_of_range, which escaped every caller (defect 5).
  const Failure positive = refusal_of("[1e309]");
  EXPECT_EQ(positive.column, 2U);
  EXPECT_EQ(positive.reason,
            "the number 1e309 is too large (numbers must lie between -1.8e308 and 1.8e308)");
  const Failure negative = refusal_of("{\"gain\": -1e309}");
  EXPECT_EQ(negative.column, 10U);
  EXPECT_THAT(negative.reason, HasSubstr("the number -1e309 is too large"));
  const Failure prompt = refusal_of("{\"prompt_id\":1e400}");
  EXPECT_EQ(prompt.where(), "line 1, column 14");
  EXPECT_THAT(prompt.reason, HasSubstr("the number 1e400 is too large"));
}

TEST(BoundedParse, AnIntegerOfFourHundredDigitsIsTooLargeAndShownShort) {
  const Failure failure = refusal_of("[" + std::string(400, '9') + "]");
  EXPECT_THAT(failure.reason, HasSubstr("is too large"));
  EXPECT_THAT(failure.reason, HasSubstr("999..."));
  EXPECT_LT(failure.reason.size(), 140U);
}

TEST(BoundedParse, LineAndColumnCountFromOne) {
  const Failure syntax = refusal_of("{\n  \"a\": 1,\n  \"b\": x\n}");
  EXPECT_EQ(syntax.where(), "line 3, column 8");
  EXPECT_THAT(syntax.reason, HasSubstr("syntax error while parsing value - invalid literal"));
  const Failure number = refusal_of("{\n  \"gain\":\n    1e999\n}");
  EXPECT_EQ(number.where(), "line 3, column 5");
  const Failure deep = refusal_of("{\n\"a\": " + nested_arrays(100));
  EXPECT_EQ(deep.where(), "line 2, column " + std::to_string(5 + kMaxDepth));
}

TEST(BoundedParse, WhatNlohmannRefusesIsRefusedWithoutItsTag) {
  for (const std::string text : {"", "   ", "{", "{} x", "[1,]", "{\"a\" 1}", "nul", "\"\\x\""}) {
    SCOPED_TRACE(text);
    const Failure failure = refusal_of(text);
    EXPECT_THAT(failure.message(), Not(HasSubstr("json.exception")));
    EXPECT_THAT(failure.message(), Not(HasSubstr("parse error at")));
    EXPECT_THAT(failure.reason, HasSubstr("syntax error"));
  }
}

TEST(BoundedParse, ParseThrowsParseErrorWithTheMessage) {
  try {
    parse("[1e309]");
    FAIL() << "1e309 should be refused";
  } catch (const ParseError& error) {
    EXPECT_EQ(std::string(error.what()), error.failure().message());
    EXPECT_EQ(error.failure().column, 2U);
  }
  std::istringstream deep(nested_arrays(1000));
  EXPECT_THROW(parse(deep), ParseError);
  std::istringstream fine("{\"a\": [1, 2]}");
  EXPECT_EQ(parse(fine)["a"][1], 2);
}

TEST(BoundedParse, AStreamGivesTheSameLineAndColumn) {
  std::istringstream syntax("{\n  \"a\": 1,\n  \"b\": x\n}");
  EXPECT_EQ(try_parse(syntax).failure.where(), "line 3, column 8");
  std::istringstream deep("{\n\"a\": " + nested_arrays(100));
  EXPECT_EQ(try_parse(deep).failure.where(), "line 2, column " + std::to_string(5 + kMaxDepth));
  std::istringstream huge("{\n  \"gain\":\n    1e999\n}");
  EXPECT_EQ(try_parse(huge).failure.where(), "line 3, column 5");
}

// /dev/zero named as a scene file (POST /sim/scene takes a path) must not be
// read into memory forever: the parse, and the reading, stop at its first byte.
TEST(BoundedParse, AStreamIsReadOnlyAsFarAsTheParseGoes) {
  std::ifstream zeros("/dev/zero", std::ios::binary);
  if (!zeros)
    GTEST_SKIP() << "no /dev/zero";
  const Parsed<nlohmann::json> parsed = try_parse(zeros);
  EXPECT_FALSE(parsed.value);
  EXPECT_EQ(parsed.failure.where(), "line 1, column 1");
  std::istringstream two("[1] [2]");
  EXPECT_FALSE(try_parse(two).value);  // one value per text: the second is refused
}

TEST(BoundedParse, CommentsOnlyWhenAllowed) {
  const std::string text = "{\n  // the lamp by the door\n  \"a\": /* one */ 1\n}";
  EXPECT_EQ(refusal_of(text).line, 2U);
  const auto parsed = try_parse(text, {.allow_comments = true});
  ASSERT_TRUE(parsed.value) << parsed.failure.message();
  EXPECT_EQ((*parsed.value)["a"], 1);
}

TEST(BoundedParse, OrderedJsonKeepsTheFileOrder) {
  const auto parsed = try_parse<nlohmann::ordered_json>("{\"z\": 1, \"a\": 2}");
  ASSERT_TRUE(parsed.value);
  EXPECT_EQ(parsed.value->begin().key(), "z");
  EXPECT_FALSE(try_parse<nlohmann::ordered_json>(nested_arrays(65)).value);
}

TEST(BoundedParse, ALongTokenIsShortenedAndTheReasonStaysAscii) {
  // A 100 kB string with a bad escape at its end, then bytes that are not UTF-8.
  const Failure long_string = refusal_of("[\"" + std::string(100000, 'a') + "\\q\"]");
  EXPECT_LT(long_string.reason.size(), 200U);
  EXPECT_THAT(long_string.reason, HasSubstr("last read: '...aaa"));
  const Failure not_utf8 = refusal_of("[\"caf\xC3\xA9 \xFF\xFE\"]");
  EXPECT_TRUE(is_ascii(not_utf8.message())) << not_utf8.message();
  EXPECT_THAT(not_utf8.reason, HasSubstr("UTF-8"));
}

TEST(BoundedParse, FailureAtCountsLinesAndColumns) {
  EXPECT_EQ(failure_at("abc", 0, "r").where(), "line 1, column 1");
  EXPECT_EQ(failure_at("abc", 2, "r").where(), "line 1, column 3");
  EXPECT_EQ(failure_at("a\nbc", 2, "r").where(), "line 2, column 1");
  EXPECT_EQ(failure_at("a\nbc", 3, "r").where(), "line 2, column 2");
  EXPECT_EQ(failure_at("a\r\nbc", 4, "r").where(), "line 2, column 2");
  EXPECT_EQ(failure_at("ab", 99, "r").where(), "line 1, column 3");  // past the end: just after it
}

}  // namespace
}  // namespace horizon::bounded_json
