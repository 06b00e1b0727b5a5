// The whole evaluation on a small noise-free bench: every light is scored for
// every map set the pipeline produced, and the ground-truth horizon maps (the
// ceiling of 8-direction interpolation) predict the true cast shadows well.

#include <gtest/gtest.h>

#include <iostream>

#include "horizon/drivers/sim_rig.hpp"
#include "horizon/tools/evaluation.hpp"

namespace horizon::tools {
namespace {

const Evaluation& small_objects_evaluation() {
  static const Evaluation evaluation = [] {
    drivers::SimRigOverrides overrides;
    overrides.scene = "small-objects";
    overrides.size = cv::Size(400, 300);
    overrides.noise = config::NoiseLevel::None;
    overrides.seed = 3;
    const SyntheticCapture capture = synthesize(drivers::default_sim_rig_config(), overrides);
    EvaluationOptions options;
    options.noise = "none";
    return evaluate(capture, options);
  }();
  return evaluation;
}

std::size_t set_index(const Evaluation& evaluation, const std::string& id) {
  for (std::size_t s = 0; s < evaluation.map_sets.size(); ++s) {
    if (evaluation.map_sets[s].id == id)
      return s;
  }
  ADD_FAILURE() << "no map set " << id;
  return 0;
}

const GroupResult& group(const Evaluation& evaluation, const std::string& id) {
  for (const GroupResult& result : evaluation.groups) {
    if (result.group.id == id)
      return result;
  }
  throw std::out_of_range("no group " + id);
}

TEST(Evaluate, ScoresEveryLightForEveryMapSet) {
  const Evaluation& evaluation = small_objects_evaluation();
  std::cout << format_table(evaluation);
  EXPECT_EQ(evaluation.scene, "small-objects");
  EXPECT_EQ(evaluation.size, cv::Size(400, 300));
  // The height field (the default method), the ridges method by both rules,
  // the integrated normals and the truth.
  ASSERT_EQ(evaluation.map_sets.size(), 5U);
  EXPECT_EQ(evaluation.map_sets[0].id, "captured");
  EXPECT_EQ(evaluation.map_sets[1].id, "captured-highest");
  EXPECT_EQ(evaluation.map_sets[2].id, "captured-first");
  for (const MapSetInfo& set : evaluation.map_sets) {
    EXPECT_TRUE(set.available) << set.id;
  }
  ASSERT_EQ(evaluation.lights.size(), 40U);
  for (const LightResult& light : evaluation.lights) {
    ASSERT_EQ(light.scores.size(), 5U);
    EXPECT_GT(light.compared_px, 100000) << light.light.name;  // of 120000
    EXPECT_GT(light.true_cast_px, 100) << light.light.name;
    for (std::size_t s = 0; s < light.scores.size(); ++s) {
      EXPECT_EQ(light.scores[s].has_value(), evaluation.map_sets[s].available);
      if (light.scores[s]) {
        EXPECT_EQ(light.scores[s]->pixels, light.compared_px);
        EXPECT_EQ(light.scores[s]->truth, light.true_cast_px);
      }
    }
  }
  ASSERT_EQ(evaluation.groups.size(), 6U);
  EXPECT_EQ(group(evaluation, "novel").lights, 32);
  // Noise-free: the normals are exact to well under a degree.
  EXPECT_LT(evaluation.normals.median_deg, 0.1);
  EXPECT_GT(evaluation.normals.pixels, 100000);
  EXPECT_FALSE(evaluation.pipeline_timings.empty());
}

// The ceiling: true horizons and normals, relit. Below 1 only through the
// interpolation between the 8 directions (worst halfway between them) and
// pixels along shadow edges.
TEST(Evaluate, TrueHorizonMapsPredictTheTrueShadows) {
  const Evaluation& evaluation = small_objects_evaluation();
  const std::size_t truth = set_index(evaluation, "truth");
  const auto iou = [&](const std::string& id) {
    const std::optional<ShadowScores>& mean = group(evaluation, id).means[truth];
    return mean ? mean->iou : 0.0;
  };
  EXPECT_GE(iou("captured"), 0.80);
  EXPECT_GE(iou("novel-20"), 0.90);
  EXPECT_GE(iou("novel-30"), 0.85);
  EXPECT_GE(iou("novel-60"), 0.70);
  EXPECT_GE(iou("novel-45-between"), 0.50);
  EXPECT_LE(group(evaluation, "novel").means[truth]->false_shadow, 0.01);
  // Integrating the normals smooths the objects' edges away: it cannot beat the ceiling.
  const std::optional<ShadowScores>& baseline =
      group(evaluation, "novel").means[set_index(evaluation, "baseline")];
  ASSERT_TRUE(baseline);
  EXPECT_LT(baseline->iou, iou("novel"));
}

}  // namespace
}  // namespace horizon::tools
