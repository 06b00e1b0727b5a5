#pragma once

// The sequencer's tests run it on the sim bench: a small, noisy, seeded rig
// whose camera delivers at once (no exposure sleeps), a lamp guard over the
// sim relays, a session store in a scratch folder, and a placer that puts the
// white reference, the checkerboard and the scene on the bench.

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "horizon/daemon/sequencer.hpp"
#include "horizon/drivers/sim_rig.hpp"
#include "horizon/sim/sim_operator_input.hpp"
#include "store_fixtures.hpp"

namespace horizon::daemon::testing {

// The sim camera with a hook before every capture, so a test can inject a
// fault at the n-th frame (the lamp of that frame is on when it runs).
class HookedCamera final : public drivers::Camera {
 public:
  explicit HookedCamera(sim::SimCamera& inner) : inner_(inner) {}
  void open() override { inner_.open(); }
  void configure(const drivers::CameraSettings& settings) override { inner_.configure(settings); }
  drivers::CameraSettings settings() const override { return inner_.settings(); }
  drivers::Frame capture(std::chrono::milliseconds timeout) override;
  std::string describe() const override { return inner_.describe(); }
  // Called with 1, 2, 3, ... for the captures after it was set.
  void set_hook(std::function<void(int)> hook);

 private:
  sim::SimCamera& inner_;
  std::mutex mutex_;
  std::function<void(int)> hook_;
  int captures_ = 0;
};

inline constexpr std::uint64_t kSeed = 11;

// sha256 of the captured images (dark and targets) of a session folder.
std::map<std::string, std::string> captured_hashes(const std::filesystem::path& folder);

using horizon::testing::ScratchDir;

class SequencerTest : public ::testing::Test {
 protected:
  SequencerTest();
  ~SequencerTest() override;

  // Short settle and prompt timeout, a 40 ms heartbeat: fast, and still the
  // real sequence.
  SequencerSettings fast_settings() const;
  void start(SequencerSettings settings);
  void start() { start(fast_settings()); }
  Sequencer& sequencer() { return *sequencer_; }

  // Runs a calibration to its end (prompts answered by the bench's button).
  std::string calibrate();
  // Starts a capture and waits for its end; returns the session id.
  std::string capture(const std::string& name = "small-objects");
  void wait_idle();

  bool all_lamps_off() const;
  // At most one contact closed at any moment of the relay log.
  bool one_lamp_at_a_time() const;
  // The channels switched on since `from`, in order.
  std::vector<int> channels_switched_on(std::chrono::steady_clock::time_point from) const;
  std::vector<Event> events() const;
  std::vector<Event> events_of(const std::string& type) const;
  int channel_of(const std::string& lamp) const { return rig_.lamp(lamp).relay_channel; }

  config::RigConfig rig_;
  drivers::SimRigOverrides overrides_;
  std::shared_ptr<sim::SimBench> bench_;
  sim::SimRelayBank* relays_ = nullptr;
  std::unique_ptr<sim::SimCamera> sim_camera_;
  std::unique_ptr<HookedCamera> camera_;
  std::unique_ptr<drivers::LampGuard> guard_;
  ScratchDir dir_{"horizon-sequencer-test", ScratchDir::Medium::memory_if_available};
  // Every write of the store and the ledger goes through it: a test can fill the disk.
  std::shared_ptr<FakeFileWriter> writer_ = std::make_shared<FakeFileWriter>();
  std::unique_ptr<SessionStore> store_;
  std::unique_ptr<LampLedger> ledger_;
  EventBus events_{4096};
  sim::SimOperatorInput button_;
  std::unique_ptr<OperatorPrompts> prompts_;
  std::atomic<int> heartbeats_{0};
  std::unique_ptr<Sequencer> sequencer_;
};

}  // namespace horizon::daemon::testing
