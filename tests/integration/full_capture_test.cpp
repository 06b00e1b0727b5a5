// A full calibration and capture through horizond's API gives the same maps,
// byte for byte, as `horizon synth` then `horizon process` of the same scene,
// seed and size: the daemon's capture path adds nothing and loses nothing.

#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "bench_daemon.hpp"
#include "bench_jobs.hpp"
#include "prepared_bench.hpp"

namespace horizon::integration {
namespace {

using namespace std::chrono_literals;

// Decoded pixels, so a difference in PNG encoding alone does not count.
bool same_pixels(const fs::path& a, const fs::path& b) {
  const cv::Mat first = cv::imread(a.string(), cv::IMREAD_UNCHANGED);
  const cv::Mat second = cv::imread(b.string(), cv::IMREAD_UNCHANGED);
  return !first.empty() && first.size() == second.size() && first.type() == second.type() &&
         cv::norm(first, second, cv::NORM_INF) == 0.0;
}

std::vector<std::string> differing_images(const fs::path& session, const fs::path& synthetic) {
  std::vector<std::string> differing;
  std::vector<std::string> images{"checkerboard.png", "dark.png"};
  for (const std::string& lamp : kLampNames) {
    images.push_back("white/" + lamp + ".png");
    images.push_back("target/" + lamp + ".png");
  }
  for (const std::string& image : images) {
    if (!same_pixels(session / image, synthetic / image)) {
      differing.push_back(image);
    }
  }
  return differing;
}

TEST(FullCapture, CalibrationAndCaptureThroughTheApiComplete) {
  run_or_fail([&] {
    const PreparedBench& bench = prepared_bench();
    EXPECT_EQ(bench.calibration_prompts,
              (std::vector<std::string>{"place_white_reference", "place_checkerboard"}));
    EXPECT_EQ(bench.capture_prompts, std::vector<std::string>{"place_target"});
    EXPECT_EQ(bench.calibration_done.value("state", ""), "complete") << bench.calibration_done;
    EXPECT_EQ(bench.capture_done.value("state", ""), "complete") << bench.capture_done;
    EXPECT_EQ(bench.capture_done.value("job", ""), "capture") << bench.capture_done;
    const nlohmann::json manifest = read_manifest(bench.session());
    EXPECT_EQ(manifest.value("state", ""), "complete");
    EXPECT_EQ(manifest["images"]["target"].size(), 8u) << manifest["images"];
    EXPECT_EQ(join_lines(manifest_mismatches(bench.session())), "");
    EXPECT_TRUE(fs::is_regular_file(bench.maps() / "maps.json"));
    EXPECT_TRUE(fs::is_regular_file(bench.session() / "preview.png") ||
                fs::is_regular_file(bench.maps() / "preview.png"))
        << "no relit preview in " << bench.session();
  });
}

TEST(FullCapture, MapsAreByteIdenticalToSynthThenProcess) {
  run_or_fail([&] {
    const PreparedBench& bench = prepared_bench();
    const ScratchDir dir("horizon-it-offline");
    const RigFiles rig = write_rig(dir.path(), bench.options);
    const fs::path synthetic = dir.path() / "synthetic";
    const fs::path maps = dir.path() / "maps";
    const ProgramRun synth = run_program({horizon_binary().string(), "synth", "--config",
                                          rig.config.string(), "--out", synthetic.string()});
    ASSERT_EQ(synth.exit_code, 0) << synth.output;
    const ProgramRun process = run_program(
        {horizon_binary().string(), "process", synthetic.string(), "--out", maps.string()});
    ASSERT_EQ(process.exit_code, 0) << process.output;

    const std::vector<std::string> images = differing_images(bench.session(), synthetic);
    EXPECT_TRUE(images.empty()) << "images whose pixels differ between the daemon's session and "
                                   "horizon synth's:\n"
                                << join_lines(images);
    const std::vector<std::string> differing =
        differing_files(bench.maps(), maps, map_image_files());
    EXPECT_TRUE(differing.empty()) << "maps that differ from horizon process's:\n"
                                   << join_lines(differing);
  });
}

}  // namespace
}  // namespace horizon::integration
