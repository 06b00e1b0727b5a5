// Issue 4's accuracy floors for normals and albedo, measured on the simulated
// bench against its exact answer, over pixels lit by at least three lamps.
// The measured figures are recorded as test properties and in docs/quality.md.

#include <gtest/gtest.h>

#include <iostream>

#include "horizon/drivers/sim_rig.hpp"
#include "quality_support.hpp"

namespace horizon::quality {
namespace {

struct Case {
  std::string scene;
  config::NoiseLevel noise;
};

std::string case_name(const testing::TestParamInfo<Case>& info) {
  std::string name =
      info.param.scene + (info.param.noise == config::NoiseLevel::None ? "_ideal" : "_realistic");
  std::replace(name.begin(), name.end(), '-', '_');
  return name;
}

const cv::Size kQualitySize(HORIZON_QUALITY_WIDTH, HORIZON_QUALITY_HEIGHT);

class NormalsOnTheBench : public testing::TestWithParam<Case> {};

TEST_P(NormalsOnTheBench, MeetTheFloors) {
  const Case& c = GetParam();
  const tools::SyntheticCapture capture = quality::capture(c.scene, c.noise, kQualitySize);
  const pipeline::PipelineResult result = pipeline::run_pipeline(capture.session);
  const NormalErrors errors =
      normal_errors(result.normals, capture.truth, lit_by_at_least(capture.truth, 3));
  std::cout << c.scene << (c.noise == config::NoiseLevel::None ? " ideal" : " realistic")
            << ": median " << errors.median_deg << " deg, p95 " << errors.p95_deg
            << " deg, albedo median " << errors.albedo_median_relative * 100 << " %, missing "
            << errors.missing_fraction * 100 << " % of " << errors.pixels << " px\n";
  // Where all eight lamps light the surface no shadow handling is involved:
  // what is left there is noise and the light photometric stereo does not
  // model (stray light, interreflection).
  const NormalErrors all_lit =
      normal_errors(result.normals, capture.truth, lit_by_at_least(capture.truth, 8));
  std::cout << "  lit by all 8: median " << all_lit.median_deg << " deg, p95 " << all_lit.p95_deg
            << " deg over " << all_lit.pixels << " px\n";
  RecordProperty("median_deg", std::to_string(errors.median_deg));
  RecordProperty("p95_deg", std::to_string(errors.p95_deg));
  RecordProperty("albedo_median_relative", std::to_string(errors.albedo_median_relative));
  if (c.noise == config::NoiseLevel::None) {
    EXPECT_LE(errors.median_deg, 1.0);
    EXPECT_LE(errors.p95_deg, 3.0);
    EXPECT_LE(errors.albedo_median_relative, 0.02);
  } else {
    EXPECT_LE(errors.median_deg, 2.5);
    EXPECT_LE(errors.p95_deg, 8.0);
  }
}

INSTANTIATE_TEST_SUITE_P(Presets, NormalsOnTheBench,
                         testing::Values(Case{"small-objects", config::NoiseLevel::None},
                                         Case{"plaster", config::NoiseLevel::None},
                                         Case{"tall-boxes", config::NoiseLevel::None},
                                         Case{"grooves", config::NoiseLevel::None},
                                         Case{"small-objects", config::NoiseLevel::Realistic},
                                         Case{"plaster", config::NoiseLevel::Realistic},
                                         Case{"tall-boxes", config::NoiseLevel::Realistic},
                                         Case{"grooves", config::NoiseLevel::Realistic}),
                         case_name);

// tall-boxes stands on a printed checkerboard (albedo 0.15 / 0.8): the
// normals must not show the print, so their error may differ from the same
// boxes on plain paper by at most 0.5 degrees.
TEST(NormalsOnThePrint, DoNotShowThePrintedPattern) {
  for (const config::NoiseLevel noise : {config::NoiseLevel::None, config::NoiseLevel::Realistic}) {
    drivers::SimRigOverrides overrides;
    overrides.scene = "tall-boxes";
    overrides.size = kQualitySize;
    overrides.noise = noise;
    const config::RigConfig rig = drivers::default_sim_rig_config();
    drivers::SimRig printed = drivers::sim_rig_from_config(rig, overrides);
    drivers::SimRig plain = printed;
    ASSERT_FALSE(plain.bench.scene.prints.empty());
    plain.bench.scene.prints.clear();
    double medians[2] = {};
    int i = 0;
    for (const drivers::SimRig* sim_rig : {&printed, &plain}) {
      const tools::SyntheticCapture capture = tools::synthesize(*sim_rig, rig.camera);
      const pipeline::PipelineResult result = pipeline::run_pipeline(capture.session);
      medians[i++] = normal_errors(result.normals, capture.truth, lit_by_at_least(capture.truth, 3))
                         .median_deg;
    }
    std::cout << (noise == config::NoiseLevel::None ? "ideal" : "realistic")
              << ": median error on the print " << medians[0] << " deg, on plain paper "
              << medians[1] << " deg\n";
    EXPECT_LE(std::abs(medians[0] - medians[1]), 0.5);
  }
}

// Lamps 700 mm away over a 437 mm wide view: the image corners see each lamp
// from a direction far from the centre's. A pipeline that took one direction
// per image (a lamp at infinity, as the centre sees it) would be wrong there on
// every surface that is not flat (a flat one is saved by its white reference),
// so this runs on plaster, bumpy up to the corners.
TEST(NormalsAtTheCorner, UseEachPixelsOwnLampDirection) {
  const tools::SyntheticCapture capture =
      quality::capture("plaster", config::NoiseLevel::None, kQualitySize);
  pipeline::Session directional = capture.session;
  for (pipeline::SessionLamp& lamp : directional.manifest.lamps) {
    lamp.position_mm = lamp.position_mm / cv::norm(lamp.position_mm) * 1e9;
  }
  cv::Mat corner = cv::Mat::zeros(kQualitySize, CV_8UC1);
  corner(cv::Rect(0, 0, kQualitySize.width / 8, kQualitySize.height / 8)).setTo(255);
  cv::bitwise_and(corner, lit_by_at_least(capture.truth, 3), corner);
  const double per_pixel =
      normal_errors(pipeline::run_pipeline(capture.session).normals, capture.truth, corner)
          .median_deg;
  const double one_direction =
      normal_errors(pipeline::run_pipeline(directional).normals, capture.truth, corner).median_deg;
  std::cout << "top-left corner: median error " << per_pixel << " deg with per-pixel lamp "
            << "directions, " << one_direction << " deg with one direction per image\n";
  EXPECT_LT(per_pixel, 0.2);
  EXPECT_GT(one_direction, 2.0 * per_pixel + 0.5);
}

}  // namespace
}  // namespace horizon::quality
