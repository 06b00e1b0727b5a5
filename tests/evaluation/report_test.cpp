// The table `horizon eval` prints and the JSON report it writes, from a
// hand-made evaluation.

#include <gtest/gtest.h>

#include "horizon/tools/evaluation.hpp"

namespace horizon::tools {
namespace {

Evaluation small_evaluation() {
  Evaluation evaluation;
  evaluation.scene = "small-objects";
  evaluation.noise = "none";
  evaluation.seed = 3;
  evaluation.size = cv::Size(400, 300);
  evaluation.pipeline_version = "horizon-pipeline/test";
  evaluation.pipeline_parameters = {{"normals", {{"min_lamps", 3}}}};
  evaluation.map_sets = {{"captured", "captured", "the pipeline's", true},
                         {"captured-highest", "highest", "the other rule", false}};
  EvaluationLight lamp;
  lamp.group = "captured";
  lamp.name = "N";
  lamp.captured_lamp = 0;
  lamp.light.kind = pipeline::RelightLight::Kind::positional;
  lamp.light.position_mm = {0.0, 495.0, 495.0};
  ShadowScores s;
  s.iou = 0.912;
  s.missed = 0.05;
  s.false_shadow = 0.0125;
  s.pixels = 1000;
  evaluation.lights.push_back({lamp, 40, 1000, {s, std::nullopt}});
  EvaluationLight novel;
  novel.group = "novel-20";
  novel.name = "N el 20";
  novel.light.azimuth_deg = 0.0;
  novel.light.elevation_deg = 20.0;
  novel.lamp = far_lamp(novel.name, 0.0, 20.0);
  ShadowScores t;
  t.iou = 0.5;
  t.missed = 0.25;
  t.false_shadow = 0.125;
  evaluation.lights.push_back({novel, 80, 990, {t, std::nullopt}});
  evaluation.groups = group_means(evaluation.lights, evaluation.map_sets.size());
  evaluation.normals.median_deg = 1.234;
  evaluation.normals.p95_deg = 4.5;
  evaluation.normals.pixels = 12345;
  evaluation.pipeline_timings = {{"geometry", 0.05}, {"normals", 0.25}};
  evaluation.evaluation_timings = {{"baseline", 0.5}};
  return evaluation;
}

TEST(EvaluationReport, TableHasARowPerGroupAndAColumnPerMapSet) {
  const std::string table = format_table(small_evaluation());
  EXPECT_NE(table.find("scene small-objects, noise none, seed 3, 400x300\n"), std::string::npos)
      << table;
  EXPECT_NE(table.find("cast-shadow IoU / missed / false        captured        highest"),
            std::string::npos)
      << table;
  EXPECT_NE(table.find("captured lamps (8, positional)          0.91/0.05/0.01  n/a"),
            std::string::npos)
      << table;
  EXPECT_NE(table.find("novel 20° (8 azimuths)                  0.50/0.25/0.12"), std::string::npos)
      << table;
  EXPECT_NE(table.find("novel lights (all 32)                   0.50/0.25/0.12"), std::string::npos)
      << table;
  EXPECT_NE(table.find("novel 30° (8 azimuths)                  n/a"), std::string::npos) << table;
  EXPECT_NE(table.find("normals: median 1.23°, p95 4.50° over 12345 px lit by ≥3 lamps"),
            std::string::npos)
      << table;
  EXPECT_NE(table.find("runtime: geometry 0.05 s, normals 0.25 s, total 0.30 s"), std::string::npos)
      << table;
  EXPECT_NE(table.find("n/a: highest"), std::string::npos) << table;
  for (std::size_t end = table.find('\n'); end != std::string::npos;
       end = table.find('\n', end + 1)) {
    EXPECT_NE(table[end - 1], ' ') << "trailing space in the table";
  }
}

TEST(EvaluationReport, JsonHoldsEveryFigure) {
  const nlohmann::json json = to_json(small_evaluation());
  EXPECT_EQ(json["format"], "horizon-eval/1");
  EXPECT_EQ(json["scene"], "small-objects");
  EXPECT_EQ(json["noise"], "none");
  EXPECT_EQ(json["seed"], 3);
  EXPECT_EQ(json["width"], 400);
  EXPECT_EQ(json["height"], 300);
  EXPECT_EQ(json["pipeline"]["version"], "horizon-pipeline/test");
  EXPECT_EQ(json["pipeline"]["parameters"]["normals"]["min_lamps"], 3);
  ASSERT_EQ(json["map_sets"].size(), 2U);
  EXPECT_EQ(json["map_sets"][1]["available"], false);
  ASSERT_EQ(json["lights"].size(), 2U);
  const nlohmann::json& lamp = json["lights"][0];
  EXPECT_EQ(lamp["kind"], "positional");
  EXPECT_EQ(lamp["position_mm"][1], 495.0);
  EXPECT_EQ(lamp["true_cast_px"], 40);
  EXPECT_EQ(lamp["compared_px"], 1000);
  EXPECT_DOUBLE_EQ(lamp["scores"]["captured"]["iou"].get<double>(), 0.912);
  EXPECT_DOUBLE_EQ(lamp["scores"]["captured"]["false"].get<double>(), 0.0125);
  EXPECT_TRUE(lamp["scores"]["captured-highest"].is_null());
  const nlohmann::json& novel = json["lights"][1];
  EXPECT_EQ(novel["kind"], "directional");
  EXPECT_EQ(novel["elevation_deg"], 20.0);
  EXPECT_NEAR(novel["truth_lamp_position_mm"][2].get<double>(), 1e6 * std::sin(20.0 * CV_PI / 180),
              1e-3);
  ASSERT_EQ(json["groups"].size(), 6U);
  EXPECT_EQ(json["groups"][0]["id"], "captured");
  EXPECT_DOUBLE_EQ(json["groups"][0]["means"]["captured"]["missed"].get<double>(), 0.05);
  EXPECT_DOUBLE_EQ(json["normals"]["p95_deg"].get<double>(), 4.5);
  EXPECT_EQ(json["timings"]["pipeline"][1]["stage"], "normals");
  EXPECT_NEAR(json["timings"]["pipeline_total_s"].get<double>(), 0.30, 1e-12);
  EXPECT_EQ(json["timings"]["evaluation"][0]["stage"], "baseline");
}

}  // namespace
}  // namespace horizon::tools
