#pragma once

// The daemon's capture chain on the sim bench, for capture_bench: the sim
// backends, the lamp guard over the sim relays, a session store in a scratch
// folder, the lamp ledger, the event bus, operator prompts answered at once by
// the bench's button, and the sequencer (as tests/daemon/sequencer_fixtures).

#include <atomic>
#include <chrono>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include "horizon/daemon/sequencer.hpp"
#include "horizon/drivers/sim_rig.hpp"
#include "horizon/sim/sim_operator_input.hpp"
#include "scratch_dir.hpp"

namespace horizon::bench {

using horizon::testing::ScratchDir;

struct CaptureRigOptions {
  cv::Size size{160, 120};
  std::chrono::milliseconds settle{200};
  double exposure_us = 50000.0;
  std::chrono::milliseconds camera_latency{30};
  bool camera_sleeps = true;  // false: frames at once (when timing does not matter)
};

class CaptureRig {
 public:
  explicit CaptureRig(const CaptureRigOptions& options) : button_(std::nullopt) {
    rig_ = drivers::default_sim_rig_config();
    // A longer exposure at a lower gain: the same image brightness (the
    // lamp checks refuse saturated images), a longer physical minimum.
    rig_.camera.gain *= rig_.camera.exposure_us / options.exposure_us;
    rig_.camera.exposure_us = options.exposure_us;
    rig_.timing.lamp_settle_ms = static_cast<int>(options.settle.count());
    drivers::SimRigOverrides overrides;
    overrides.size = options.size;
    overrides.seed = 11;
    overrides.noise = config::NoiseLevel::Realistic;
    const drivers::SimRig sim = drivers::sim_rig_from_config(rig_, overrides);
    bench_ = std::make_shared<sim::SimBench>(sim.bench);
    auto relays = std::make_unique<sim::SimRelayBank>(sim.relays, bench_);
    relays_ = relays.get();
    sim::SimCameraParams camera = sim.camera;
    camera.sleep = options.camera_sleeps;
    camera.latency = options.camera_latency;
    camera_ = std::make_unique<sim::SimCamera>(bench_, camera);
    camera_->open();
    camera_->configure({rig_.camera.exposure_us, rig_.camera.gain, 0, 0, ""});
    guard_ =
        std::make_unique<drivers::LampGuard>(std::move(relays), drivers::lamp_guard_settings(rig_));
    store_ = daemon::SessionStore::open(dir_.path() / "state");
    ledger_ = std::make_unique<daemon::LampLedger>(dir_.path() / "lamps.json", lamp_names());
    prompts_ = std::make_unique<daemon::OperatorPrompts>(events_, &button_);
    button_.answer_every_prompt(true);

    daemon::SequencerSettings settings = daemon::sequencer_settings(rig_);
    settings.capture.settle = options.settle;
    settings.prompt_timeout = std::chrono::seconds(10);
    const daemon::SequencerParts parts{rig_,     *guard_, *camera_, *store_,
                                       *ledger_, events_, *prompts_};
    const daemon::TargetPlacer placer = [this](const std::string& kind) {
      // The prompt was answered: what follows is the dark frame and the lamps.
      placed_ = std::chrono::steady_clock::now();
      if (kind == "place_white_reference") {
        bench_->place(sim::Target::WhiteReference);
      } else if (kind == "place_checkerboard") {
        bench_->place(sim::Target::Checkerboard);
      } else if (kind == "place_target") {
        bench_->place(sim::Target::Scene);
      }
    };
    settings_ = settings;
    sequencer_ = std::make_unique<daemon::Sequencer>(parts, std::move(settings), placer);
  }
  ~CaptureRig() { sequencer_.reset(); }
  CaptureRig(const CaptureRig&) = delete;
  CaptureRig& operator=(const CaptureRig&) = delete;

  static std::vector<std::string> lamp_names() {
    return {"N", "NE", "E", "SE", "S", "SW", "W", "NW"};
  }

  void calibrate() {
    const std::string id = sequencer_->start_calibration("bench");
    wait_idle();
    const daemon::CalibrationInfo info = store_->calibration(id);
    if (info.state != daemon::kComplete) {
      throw std::runtime_error("the calibration failed: " +
                               (info.failure ? info.failure->message : info.state));
    }
  }

  // Starts a capture, waits for its end and checks it completed; its id.
  std::string capture() {
    const std::string id = sequencer_->start_capture("small-objects");
    wait_idle();
    const daemon::SessionInfo info = store_->session(id);
    if (info.state != daemon::kComplete) {
      throw std::runtime_error("the capture failed: " +
                               (info.failure ? info.failure->message : info.state));
    }
    return id;
  }

  void wait_idle() {
    if (!sequencer_->wait_idle(std::chrono::minutes(30))) {
      throw std::runtime_error("the job never ended");
    }
  }

  const config::RigConfig& rig() const { return rig_; }
  const daemon::SequencerSettings& settings() const { return settings_; }
  const sim::SimRelayBank& relays() const { return *relays_; }
  daemon::SessionStore& store() { return *store_; }
  const daemon::EventBus& events() const { return events_; }
  const std::filesystem::path& scratch() const { return dir_.path(); }
  // When the last prompt was answered (the job's images start then).
  std::chrono::steady_clock::time_point placed() const { return placed_.load(); }

 private:
  config::RigConfig rig_;
  std::shared_ptr<sim::SimBench> bench_;
  sim::SimRelayBank* relays_ = nullptr;
  std::unique_ptr<sim::SimCamera> camera_;
  std::unique_ptr<drivers::LampGuard> guard_;
  // On the tmpfs: the disk's fsyncs are not what is measured.
  ScratchDir dir_{"horizon-capture-bench", ScratchDir::Medium::memory_if_available};
  std::unique_ptr<daemon::SessionStore> store_;
  std::unique_ptr<daemon::LampLedger> ledger_;
  daemon::EventBus events_{4096};
  sim::SimOperatorInput button_;
  std::unique_ptr<daemon::OperatorPrompts> prompts_;
  daemon::SequencerSettings settings_;
  // Written on the sequencer's thread, read after the job ended.
  std::atomic<std::chrono::steady_clock::time_point> placed_{};
  std::unique_ptr<daemon::Sequencer> sequencer_;
};

}  // namespace horizon::bench
