// The rig configs shown in docs/config.md must stay valid as the schema grows.

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "config_test_support.hpp"

namespace horizon::config::testing {
namespace {

// The ```json blocks of a Markdown file that are whole rig configs.
std::vector<std::string> rig_blocks(const std::string& markdown) {
  std::vector<std::string> blocks;
  const std::string open = "```json\n";
  for (auto start = markdown.find(open); start != std::string::npos;
       start = markdown.find(open, start)) {
    start += open.size();
    const auto end = markdown.find("```", start);
    const std::string block = markdown.substr(start, end - start);
    if (block.find("\"horizon-rig/1\"") != std::string::npos)
      blocks.push_back(block);
    start = end;
  }
  return blocks;
}

TEST(DocsExamples, EveryRigConfigInTheDocsLoads) {
  std::ifstream stream(HORIZON_SOURCE_DIR "/docs/config.md");
  ASSERT_TRUE(stream) << "docs/config.md is missing";
  std::ostringstream markdown;
  markdown << stream.rdbuf();
  const auto blocks = rig_blocks(markdown.str());
  ASSERT_EQ(blocks.size(), 2u);
  for (const auto& block : blocks)
    EXPECT_THAT(issues_of_text(block), ::testing::SizeIs(0)) << block;
}

TEST(DocsExamples, CompleteExampleIsTheGpioExampleFile) {
  std::ifstream stream(HORIZON_SOURCE_DIR "/docs/config.md");
  std::ostringstream markdown;
  markdown << stream.rdbuf();
  const auto blocks = rig_blocks(markdown.str());
  ASSERT_FALSE(blocks.empty());
  EXPECT_EQ(Json::parse(blocks[0]), example("rig.gpio-v4l2.json"));
}

}  // namespace
}  // namespace horizon::config::testing
