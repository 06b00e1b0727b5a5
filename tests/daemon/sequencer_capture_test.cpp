// The capture job on the sim bench, end to end: the session complete, its
// maps and relit preview in place, and the maps byte-identical to the offline
// pipeline on a synthetic session of the same rig and seed (what the
// acceptance test compares through the daemon).

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

#include "horizon/pipeline/io/sha256.hpp"
#include "horizon/pipeline/runner.hpp"
#include "horizon/tools/synthetic_session.hpp"
#include "sequencer_fixtures.hpp"

namespace horizon::daemon::testing {
namespace {

namespace fs = std::filesystem;

std::string bytes_of(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The map PNGs of a maps folder, by relative path.
std::map<std::string, std::string> map_images(const fs::path& folder) {
  std::map<std::string, std::string> images;
  for (const auto& entry : fs::recursive_directory_iterator(folder)) {
    const std::string file = fs::relative(entry.path(), folder).string();
    if (entry.is_regular_file() && entry.path().extension() == ".png" && file != "preview.png") {
      images[file] = bytes_of(entry.path());
    }
  }
  return images;
}

TEST_F(SequencerTest, ACaptureMakesTheSameMapsAsTheOfflinePipeline) {
  start();
  calibrate();
  const auto before = std::chrono::steady_clock::now();
  const std::string id = capture();
  const SessionInfo info = store_->session(id);
  ASSERT_EQ(info.state, kComplete) << (info.failure ? info.failure->message : "");
  const fs::path maps = store_->maps_folder(id);
  EXPECT_TRUE(fs::exists(maps / "maps.json"));
  EXPECT_TRUE(fs::exists(maps / "preview.png"));
  EXPECT_FALSE(fs::exists(maps.parent_path() / ".maps-staging"));
  // maps.json names the finished session.json, not the one still `capturing`.
  EXPECT_EQ(read_json(maps / "maps.json").at("session").at("sha256"),
            pipeline::sha256_file(store_->session_folder(id) / "session.json"));

  // Dark first, then each lamp once in standard order, one at a time.
  std::vector<int> expected;
  for (const char* lamp : config::kLampNames) {
    expected.push_back(channel_of(lamp));
  }
  EXPECT_EQ(channels_switched_on(before), expected);
  EXPECT_TRUE(one_lamp_at_a_time());
  EXPECT_TRUE(all_lamps_off());

  // Each image's details are kept beside it.
  const nlohmann::json manifest = read_json(store_->session_folder(id) / "session.json");
  const nlohmann::json& north = manifest.at("images").at("target").at("N");
  for (const char* key :
       {"captured_at", "mean", "saturated_fraction", "attempts", "frames_dropped"}) {
    EXPECT_TRUE(north.contains(key)) << key;
  }

  // The same rig and seed through `horizon synth` -> `horizon process`.
  const tools::SyntheticCapture synth = tools::synthesize(rig_, overrides_);
  const pipeline::PipelineParams params;
  const pipeline::PipelineResult result = pipeline::run_pipeline(synth.session, params);
  // The manifest and the images first: the cause of any difference in the maps.
  const pipeline::SessionManifest stored = store_->session_manifest(id);
  EXPECT_EQ(stored.lamps, synth.session.manifest.lamps);
  EXPECT_EQ(stored.camera, synth.session.manifest.camera);
  ASSERT_TRUE(stored.geometry.checkerboard);
  const pipeline::CheckerboardGeometry& board = *stored.geometry.checkerboard;
  const pipeline::CheckerboardGeometry& synth_board = *synth.session.manifest.geometry.checkerboard;
  EXPECT_EQ(board.inner_cols, synth_board.inner_cols);
  EXPECT_EQ(board.inner_rows, synth_board.inner_rows);
  EXPECT_EQ(board.square_mm, synth_board.square_mm);
  const pipeline::Session session = pipeline::read_session(store_->session_folder(id));
  for (const auto& [lamp, image] : synth.session.images.target) {
    EXPECT_EQ(cv::norm(session.images.target.at(lamp), image, cv::NORM_INF), 0.0) << lamp;
    EXPECT_EQ(
        cv::norm(session.images.white.at(lamp), synth.session.images.white.at(lamp), cv::NORM_INF),
        0.0)
        << lamp;
  }
  EXPECT_EQ(cv::norm(session.images.dark, synth.session.images.dark, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(session.images.checkerboard, synth.session.images.checkerboard, cv::NORM_INF),
            0.0);

  const ScratchDir offline;
  pipeline::write_maps(offline.path(),
                       pipeline::to_maps(result, synth.session, params, std::string(64, '0')));
  const auto expected_maps = map_images(offline.path());
  const auto daemon_maps = map_images(maps);
  ASSERT_EQ(expected_maps.size(), 18U);  // 16 horizons (the height field), normals, albedo
  for (const auto& [file, bytes] : expected_maps) {
    ASSERT_TRUE(daemon_maps.count(file)) << file;
    EXPECT_TRUE(daemon_maps.at(file) == bytes) << file << " differs from the offline pipeline's";
  }

  // A complete session cannot be resumed.
  try {
    sequencer().resume(id);
    ADD_FAILURE() << "a complete session was resumed";
  } catch (const SequencerRefusal& refusal) {
    EXPECT_EQ(refusal.code(), "not_resumable");
  }
}

TEST_F(SequencerTest, AFailedPipelineIsRerunByAResumeWithoutCapturingAgain) {
  start();
  calibrate();
  // A residual limit no board can meet makes the pipeline's geometry fail.
  SequencerSettings strict = fast_settings();
  strict.pipeline.geometry.max_rms_mm = 1e-9;
  start(strict);
  const std::string id = capture();
  SessionInfo info = store_->session(id);
  ASSERT_EQ(info.state, kFailed);
  ASSERT_TRUE(info.failure);
  EXPECT_EQ(info.failure->code, "pipeline_failed");
  EXPECT_FALSE(std::filesystem::exists(store_->maps_folder(id)));
  EXPECT_TRUE(store_->missing_images(id).empty());
  const auto images = file_hashes(store_->session_folder(id));

  start();
  const std::size_t prompts_before = events_of("prompt").size();
  const auto resumed = std::chrono::steady_clock::now();
  sequencer().resume(id);
  wait_idle();
  info = store_->session(id);
  EXPECT_EQ(info.state, kComplete) << (info.failure ? info.failure->message : "");
  EXPECT_TRUE(channels_switched_on(resumed).empty()) << "no lamp for a pipeline-only resume";
  EXPECT_EQ(events_of("prompt").size(), prompts_before) << "nothing to place";
  EXPECT_TRUE(std::filesystem::exists(store_->maps_folder(id) / "preview.png"));
  const auto after = file_hashes(store_->session_folder(id));
  for (const auto& [file, hash] : images) {
    if (file != "session.json") {
      EXPECT_EQ(after.at(file), hash) << file;
    }
  }
}

}  // namespace
}  // namespace horizon::daemon::testing
