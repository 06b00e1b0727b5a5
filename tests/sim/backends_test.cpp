// The sim backends: the bench, the relay board and the camera, with their faults.

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <thread>

#include "horizon/drivers/hardware_fault.hpp"
#include "horizon/sim/session_render.hpp"
#include "horizon/sim/sim_camera.hpp"
#include "horizon/sim/sim_relay_bank.hpp"
#include "scratch_dir.hpp"
#include "sim_test_support.hpp"

namespace horizon::sim {
namespace {

using drivers::FaultCode;
using drivers::HardwareFault;
using namespace std::chrono_literals;

std::shared_ptr<SimBench> small_bench() {
  BenchParams params;
  params.render = testing::small_setup();
  params.render.optics.stray_light = 0.02;
  params.scene = preset_scene("tall-boxes");
  return std::make_shared<SimBench>(params);
}

using horizon::testing::ScratchDir;

double mean_of(const drivers::Frame& frame) {
  return cv::mean(frame.image)[0] / 65535.0;
}

SimCameraParams fast_camera(NoisePreset noise = NoisePreset::None) {
  SimCameraParams params;
  params.sensor = sensor_preset(noise);
  params.sleep = false;
  return params;
}

TEST(SimRelayBank, LogsEverySwitchWithSteadyTimestamps) {
  auto bench = small_bench();
  SimRelayBank relays({8, {}, {}}, bench);
  const auto before = std::chrono::steady_clock::now();
  relays.set(2, true);
  relays.set(2, false);
  relays.all_off();
  const std::vector<RelaySwitch> log = relays.log();
  ASSERT_EQ(log.size(), 10U);  // two switches and all eight channels off
  EXPECT_EQ(log[0].channel, 2);
  EXPECT_TRUE(log[0].on);
  EXPECT_FALSE(log[1].on);
  EXPECT_GE(log[0].time, before);
  for (std::size_t i = 1; i < log.size(); ++i) {
    EXPECT_GE(log[i].time, log[i - 1].time);
  }
  EXPECT_EQ(relays.describe(), "sim relay bank (8 channels)");
}

TEST(SimRelayBank, SwitchesTheBenchLamps) {
  auto bench = small_bench();
  SimRelayBank relays({8, {}, {7, 6, 5, 4, 3, 2, 1, 0}}, bench);  // wired in reverse
  relays.set(1, true);
  std::vector<bool> expected(8, false);
  expected[6] = true;
  EXPECT_EQ(bench->lamps_lit(), expected);
  EXPECT_THROW(relays.set(8, true), std::out_of_range);
}

// A new process (here: a new object) sees the lamp a killed one left on, and
// all_off() clears it in the file too.
TEST(SimRelayBank, StateFileOutlivesTheProcess) {
  const ScratchDir dir;
  const auto file = dir.path() / "relays.json";
  {
    SimRelayBank first({8, file, {}});
    first.set(4, true);
    // No destructor clean-up: the object just goes away, as after kill -9.
  }
  EXPECT_EQ(read_relay_state(file)[4], true);
  auto bench = small_bench();
  SimRelayBank second({8, file, {}}, bench);
  EXPECT_TRUE(second.read_back().value()[4]);
  EXPECT_TRUE(bench->lamps_lit()[4]) << "the lamp is still lit on the bench";
  second.all_off();
  EXPECT_FALSE(read_relay_state(file)[4]);
  for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
    EXPECT_EQ(entry.path(), file) << "a temporary file was left behind: " << entry.path();
  }
  EXPECT_FALSE(bench->lamps_lit()[4]);
}

// Two boards on one state file at once, as the lamp guardian and systemd's
// ExecStopPost all-off after a watchdog abort: every write lands whole and
// none fails because the other took its temporary file.
TEST(SimRelayBank, TwoWritersAtOnceNeverBreakEachOther) {
  const ScratchDir dir;
  const auto file = dir.path() / "relays.state";
  std::atomic<int> failures{0};
  const auto writer = [&](int channel) {
    SimRelayBank board({8, file, {}});
    for (int i = 0; i < 100; ++i) {
      try {
        board.set(channel, i % 2 == 0);
      } catch (const std::exception&) {
        ++failures;
      }
    }
  };
  std::thread first(writer, 1);
  std::thread second(writer, 6);
  first.join();
  second.join();
  EXPECT_EQ(failures, 0);
  EXPECT_EQ(read_relay_state(file).size(), 8U);
  for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
    EXPECT_EQ(entry.path(), file) << "left behind: " << entry.path();
  }
}

TEST(SimRelayBank, StateFileFolderIsCreatedAndGarbageIsAFault) {
  const ScratchDir dir;
  const auto file = dir.path() / "state" / "relays.json";
  SimRelayBank relays({8, file, {}});
  relays.set(1, true);
  EXPECT_TRUE(read_relay_state(file)[1]);
  std::ofstream(file) << "not json";
  try {
    SimRelayBank broken({8, file, {}});
    FAIL() << "expected a fault";
  } catch (const HardwareFault& fault) {
    EXPECT_EQ(fault.code(), FaultCode::IoError);
  }
}

TEST(SimRelayBank, StuckRelayShowsInReadBack) {
  SimRelayBank relays({8, {}, {}});
  relays.set(3, true);
  relays.stick(3);
  relays.set(3, false);
  EXPECT_TRUE(relays.read_back().value()[3]) << "welded contacts stay closed";
  EXPECT_FALSE(relays.log().back().applied);
  relays.repair(3);
  relays.set(3, false);
  EXPECT_FALSE(relays.read_back().value()[3]);
}

// What a channel was told, apart from where its contacts are: a welded
// relay told off is commanded off with its contacts still closed; a board
// restarted over a state file starts from what the file says.
TEST(SimRelayBank, CommandedIsWhatEachChannelWasLastToldWhateverTheLog) {
  const ScratchDir dir;
  const auto file = dir.path() / "relays.json";
  SimRelayBank relays({8, file, {}});
  EXPECT_EQ(relays.commanded(), std::vector<bool>(8, false));
  relays.set(3, true);
  relays.set(5, true);
  relays.stick(3);
  relays.set(3, false);
  std::vector<bool> expected(8, false);
  expected[5] = true;
  EXPECT_EQ(relays.commanded(), expected);
  EXPECT_TRUE(relays.contacts()[3]) << "welded contacts stay closed";
  expected[3] = true;
  EXPECT_EQ(SimRelayBank({8, file, {}}).commanded(), expected) << "as the state file left it";
  relays.all_off();
  EXPECT_EQ(relays.commanded(), std::vector<bool>(8, false));
  relays.set(5, true);
  relays.clear_log();
  EXPECT_TRUE(relays.log().empty());
  EXPECT_TRUE(relays.commanded()[5]) << "a cleared log forgets nothing else";
  EXPECT_TRUE(relays.contacts()[5]);
}

TEST(SimRelayBank, DeadLampSwitchesButStaysDark) {
  auto bench = small_bench();
  bench->place(Target::WhiteReference);
  SimRelayBank relays({8, {}, {}}, bench);
  SimCamera camera(bench, fast_camera());
  camera.open();
  relays.kill_lamp(0);
  relays.set(0, true);
  EXPECT_TRUE(relays.read_back().value()[0]);
  EXPECT_LT(mean_of(camera.capture(1s)), 1e-3) << "no light from a dead bulb";
  relays.repair(0);
  EXPECT_GT(mean_of(camera.capture(1s)), 0.2);
}

TEST(SimRelayBank, UnpluggedBoardFails) {
  SimRelayBank relays({8, {}, {}});
  relays.unplug();
  try {
    relays.set(0, true);
    FAIL();
  } catch (const HardwareFault& fault) {
    EXPECT_EQ(fault.code(), FaultCode::DeviceGone);
  }
}

TEST(SimBench, CameraSeesWhatIsPlacedAndLit) {
  auto bench = small_bench();
  SimCamera camera(bench, fast_camera());
  camera.open();
  bench->place(Target::WhiteReference);
  EXPECT_LT(mean_of(camera.capture(1s)), 1e-4) << "all lamps off: dark frame";
  bench->set_lamp(0, true);
  const double white = mean_of(camera.capture(1s));
  bench->place(Target::Scene);
  const double scene = mean_of(camera.capture(1s));
  EXPECT_GT(white, 0.25);
  EXPECT_LT(scene, 0.8 * white) << "the printed checkerboard is darker than white";
  bench->set_lamp(1, true);
  EXPECT_GT(mean_of(camera.capture(1s)), 1.6 * scene) << "two lamps add";
  EXPECT_STREQ(target_name(bench->placed()), "scene");
}

TEST(SimCamera, ExposureAndGainScaleTheSignalAndAreReported) {
  auto bench = small_bench();
  bench->place(Target::WhiteReference);
  bench->set_lamp(2, true);
  SimCamera camera(bench, fast_camera());
  camera.open();
  camera.configure({10000.0, 1.0, 0, 0, ""});
  const drivers::Frame one = camera.capture(1s);
  camera.configure({20000.0, 1.0, 0, 0, ""});
  const drivers::Frame two = camera.capture(1s);
  EXPECT_NEAR(mean_of(two) / mean_of(one), 2.0, 1e-3);
  camera.configure({10000.0, 2.0, 0, 0, ""});
  EXPECT_NEAR(mean_of(camera.capture(1s)) / mean_of(one), 2.0, 1e-3);
  EXPECT_EQ(two.metadata.exposure_us, 20000.0);
  EXPECT_EQ(two.metadata.sequence, one.metadata.sequence + 1);
  EXPECT_EQ(one.image.type(), CV_16UC1);
  EXPECT_EQ(one.image.cols, 320);
  EXPECT_THROW(camera.configure({10000.0, 1.0, 640, 480, ""}), HardwareFault);
}

TEST(SimCamera, TakesExposurePlusLatency) {
  auto bench = small_bench();
  SimCameraParams params = fast_camera();
  params.sleep = true;
  params.latency = 40ms;
  SimCamera camera(bench, params);
  camera.open();
  camera.configure({20000.0, 1.0, 0, 0, ""});
  const auto start = std::chrono::steady_clock::now();
  const drivers::Frame frame = camera.capture(1s);
  const auto took = std::chrono::steady_clock::now() - start;
  EXPECT_GE(took, 60ms);
  EXPECT_LT(took, 1s);
  EXPECT_GE(frame.metadata.timestamp, start);
}

TEST(SimCamera, InjectedTimeoutThrowsAfterTheTimeout) {
  auto bench = small_bench();
  SimCameraParams params = fast_camera();
  params.sleep = true;
  params.latency = 1ms;
  SimCamera camera(bench, params);
  camera.open();
  camera.configure({1000.0, 1.0, 0, 0, ""});
  camera.inject_timeouts(1);
  const auto start = std::chrono::steady_clock::now();
  try {
    camera.capture(50ms);
    FAIL() << "expected a timeout";
  } catch (const HardwareFault& fault) {
    EXPECT_EQ(fault.code(), FaultCode::FrameTimeout);
    EXPECT_GE(std::chrono::steady_clock::now() - start, 50ms);
  }
  EXPECT_NO_THROW(camera.capture(50ms)) << "the next frame arrives";
}

TEST(SimCamera, TimeoutShorterThanTheExposureFails) {
  auto bench = small_bench();
  SimCamera camera(bench, fast_camera());
  camera.open();
  camera.configure({200000.0, 1.0, 0, 0, ""});
  try {
    camera.capture(100ms);
    FAIL();
  } catch (const HardwareFault& fault) {
    EXPECT_EQ(fault.code(), FaultCode::FrameTimeout);
  }
}

TEST(SimCamera, DroppedFrameAndOverexposure) {
  auto bench = small_bench();
  bench->place(Target::WhiteReference);
  bench->set_lamp(0, true);
  SimCamera camera(bench, fast_camera());
  camera.open();
  camera.inject_dropped_frames(1);
  try {
    camera.capture(1s);
    FAIL();
  } catch (const HardwareFault& fault) {
    EXPECT_EQ(fault.code(), FaultCode::FrameDropped);
  }
  EXPECT_EQ(camera.capture(1s).metadata.saturated_pixels, 0);
  camera.inject_overexposure(1);
  const drivers::Frame burnt = camera.capture(1s);
  EXPECT_GT(burnt.metadata.saturated_pixels, 320 * 240 * 9 / 10);
  EXPECT_EQ(camera.capture(1s).metadata.saturated_pixels, 0);
}

TEST(SimCamera, CaptureBeforeOpenIsMisuse) {
  SimCamera camera(small_bench(), fast_camera());
  EXPECT_THROW(camera.capture(1s), std::logic_error);
}

// Repeated captures of one state get fresh noise (so averaging frames works),
// and a second camera capturing in the same order gets the same frames.
TEST(SimCamera, NoiseIsFreshPerFrameAndReproducible) {
  auto bench = small_bench();
  bench->place(Target::WhiteReference);
  bench->set_lamp(0, true);
  SimCamera a(bench, fast_camera(NoisePreset::Realistic));
  SimCamera b(bench, fast_camera(NoisePreset::Realistic));
  a.open();
  b.open();
  const cv::Mat a1 = a.capture(1s).image;
  const cv::Mat a2 = a.capture(1s).image;
  const cv::Mat b1 = b.capture(1s).image;
  EXPECT_GT(cv::norm(a1, a2, cv::NORM_L1), 0.0);
  EXPECT_EQ(cv::norm(a1, b1, cv::NORM_INF), 0.0);
  const ExposedFrame direct =
      bench_frame(*bench, Exposure{}, sensor_preset(NoisePreset::Realistic), 1, 0);
  EXPECT_EQ(cv::norm(a1, direct.image, cv::NORM_INF), 0.0) << "the same frame horizon synth writes";
}

}  // namespace
}  // namespace horizon::sim

namespace horizon::sim {
namespace {

// The in-memory session: every image, in capture order, each the frame a sim
// camera would deliver first for that bench state.
TEST(SessionRender, RendersEveryImageOfASession) {
  auto bench = std::make_shared<SimBench>(
      BenchParams{testing::small_setup(), preset_scene("grooves"), {}, 1.0});
  std::vector<std::string> order;
  const SensorParams sensor = sensor_preset(NoisePreset::Realistic);
  const SyntheticSession session = render_session(
      *bench, Exposure{}, sensor, 5, [&](const std::string& name, int index, int total) {
        order.push_back(name);
        EXPECT_EQ(index, static_cast<int>(order.size()));
        EXPECT_EQ(total, 18);
      });
  ASSERT_EQ(order.size(), 18U);
  EXPECT_EQ(order.front(), "white/N");
  EXPECT_EQ(order[8], "checkerboard");
  EXPECT_EQ(order.back(), "dark");
  EXPECT_EQ(session.white.size(), 8U);
  EXPECT_EQ(session.target.size(), 8U);
  EXPECT_LT(cv::mean(session.dark)[0], 0.01 * cv::mean(session.white.at("N"))[0]);
  EXPECT_GT(cv::mean(session.white.at("SW"))[0], 0.3 * 65535);
  // A camera capturing the scene under lamp E gets the same frame first.
  bench->set_lamp(2, true);
  SimCameraParams params;
  params.sensor = sensor;
  params.seed = 5;
  params.sleep = false;
  SimCamera camera(bench, params);
  camera.open();
  EXPECT_EQ(
      cv::norm(camera.capture(std::chrono::seconds(1)).image, session.target.at("E"), cv::NORM_INF),
      0.0);
}

}  // namespace
}  // namespace horizon::sim
