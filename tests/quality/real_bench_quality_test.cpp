// Issue 15's bench as unkind as a real one, and issue 16's height field:
// the 2-euro coin on craft foam through the dome (unequal lamps, a tilted
// camera, reflector beams, JPEG) processed without a white reference, as an
// import of another lab's capture is. Floors a little below what was
// measured (docs/quality.md, "Horizon methods side by side"); the issue's
// own targets are higher and docs/quality.md says how far they are.

#include <gtest/gtest.h>

#include <iostream>

#include "horizon/config/load.hpp"
#include "horizon/tools/evaluation.hpp"
#include "horizon/tools/synthetic_session.hpp"

namespace horizon::quality {
namespace {

const tools::GroupResult& group(const tools::Evaluation& e, const std::string& id) {
  for (const tools::GroupResult& g : e.groups) {
    if (g.group.id == id)
      return g;
  }
  throw std::runtime_error("no group " + id);
}

std::size_t set_index(const tools::Evaluation& e, const std::string& id) {
  for (std::size_t i = 0; i < e.map_sets.size(); ++i) {
    if (e.map_sets[i].id == id)
      return i;
  }
  throw std::runtime_error("no map set " + id);
}

TEST(RealBenches, TheDomeCoinWithoutACardKeepsItsShadowsAtLightsNeverCaptured) {
  drivers::SimRigOverrides overrides;
  overrides.scene = "coin-on-foam";
  overrides.size = cv::Size(800, 600);
  overrides.noise = config::NoiseLevel::Realistic;
  overrides.seed = 1;
  tools::SyntheticCapture capture = tools::synthesize(
      config::load_rig_config(HORIZON_SOURCE_DIR "/config/rig.sim-dome.json"), overrides);
  tools::drop_white_reference(capture);
  const tools::Evaluation e = tools::evaluate(capture);
  std::cout << tools::format_table(e);
  const tools::GroupResult& novel = group(e, tools::kAllNovelGroup);
  const auto& height_field = novel.means[set_index(e, "captured")];
  const auto& ridges = novel.means[set_index(e, "captured-highest")];
  ASSERT_TRUE(height_field && ridges);
  RecordProperty("novel_iou", std::to_string(height_field->iou));
  RecordProperty("novel_length_error", std::to_string(height_field->length_error));
  // Measured 0.42 IoU and 34 % length error (the ridges method: 0.31, 60 %);
  // the issue asks 20 %.
  EXPECT_GE(height_field->iou, 0.40);
  EXPECT_LE(height_field->length_error, 0.37);
  EXPECT_GT(height_field->iou, ridges->iou + 0.05);
  EXPECT_LT(height_field->length_error, ridges->length_error - 0.15);
  // False shadows on the foam stay rare.
  EXPECT_LE(height_field->false_shadow, 0.05);
}

}  // namespace
}  // namespace horizon::quality
