#include "sequencer_fixtures.hpp"

#include <gtest/gtest.h>

namespace horizon::daemon::testing {

using namespace std::chrono_literals;

drivers::Frame HookedCamera::capture(std::chrono::milliseconds timeout) {
  std::function<void(int)> hook;
  int number = 0;
  {
    const std::lock_guard lock(mutex_);
    hook = hook_;
    number = ++captures_;
  }
  if (hook) {
    hook(number);
  }
  return inner_.capture(timeout);
}

void HookedCamera::set_hook(std::function<void(int)> hook) {
  const std::lock_guard lock(mutex_);
  hook_ = std::move(hook);
  captures_ = 0;
}

std::map<std::string, std::string> captured_hashes(const std::filesystem::path& folder) {
  std::map<std::string, std::string> hashes;
  for (const auto& [file, hash] : file_hashes(folder)) {
    if (file == "dark.png" || file.starts_with("target/")) {
      hashes[file] = hash;
    }
  }
  return hashes;
}

SequencerTest::SequencerTest() : button_(std::nullopt) {
  rig_ = drivers::default_sim_rig_config();
  overrides_.size = cv::Size(160, 120);
  overrides_.seed = kSeed;
  overrides_.noise = config::NoiseLevel::Realistic;
  // As make_sim_backends, but with a camera that delivers at once.
  const drivers::SimRig sim = drivers::sim_rig_from_config(rig_, overrides_);
  bench_ = std::make_shared<sim::SimBench>(sim.bench);
  auto relays = std::make_unique<sim::SimRelayBank>(sim.relays, bench_);
  relays_ = relays.get();
  sim::SimCameraParams camera = sim.camera;
  camera.sleep = false;
  sim_camera_ = std::make_unique<sim::SimCamera>(bench_, camera);
  camera_ = std::make_unique<HookedCamera>(*sim_camera_);
  camera_->open();
  camera_->configure({rig_.camera.exposure_us, rig_.camera.gain, 0, 0, ""});
  guard_ =
      std::make_unique<drivers::LampGuard>(std::move(relays), drivers::lamp_guard_settings(rig_));
  StoreOptions options;
  options.file_writer = writer_;
  store_ = SessionStore::open(dir_.path() / "state", options);
  ledger_ = std::make_unique<LampLedger>(dir_.path() / "state" / "lamps.json", kLamps,
                                         LampLedgerParams{}, writer_);
  prompts_ = std::make_unique<OperatorPrompts>(events_, &button_);
  button_.answer_every_prompt(true);
}

SequencerTest::~SequencerTest() {
  sequencer_.reset();
}

SequencerSettings SequencerTest::fast_settings() const {
  SequencerSettings settings = sequencer_settings(rig_);
  settings.capture.settle = 5ms;
  settings.prompt_timeout = 10s;
  settings.heartbeat_interval = 40ms;
  return settings;
}

void SequencerTest::start(SequencerSettings settings) {
  sequencer_.reset();
  const SequencerParts parts{rig_, *guard_, *camera_, *store_, *ledger_, events_, *prompts_};
  const TargetPlacer placer = [this](const std::string& kind) {
    if (kind == "place_white_reference") {
      bench_->place(sim::Target::WhiteReference);
    } else if (kind == "place_checkerboard") {
      bench_->place(sim::Target::Checkerboard);
    } else if (kind == "place_target") {
      bench_->place(sim::Target::Scene);
    }
  };
  sequencer_ =
      std::make_unique<Sequencer>(parts, std::move(settings), placer, [this] { ++heartbeats_; });
}

void SequencerTest::wait_idle() {
  ASSERT_TRUE(sequencer_->wait_idle(60s)) << "the job never ended";
}

std::string SequencerTest::calibrate() {
  const std::string id = sequencer_->start_calibration("bench");
  wait_idle();
  const CalibrationInfo info = store_->calibration(id);
  EXPECT_EQ(info.state, kComplete) << (info.failure ? info.failure->message : "");
  return id;
}

std::string SequencerTest::capture(const std::string& name) {
  const std::string id = sequencer_->start_capture(name);
  wait_idle();
  return id;
}

bool SequencerTest::all_lamps_off() const {
  const std::vector<bool> contacts = relays_->contacts();
  return std::none_of(contacts.begin(), contacts.end(), [](bool on) { return on; });
}

bool SequencerTest::one_lamp_at_a_time() const {
  std::vector<bool> contacts(static_cast<std::size_t>(relays_->channel_count()), false);
  for (const sim::RelaySwitch& entry : relays_->log()) {
    if (entry.applied) {
      contacts[static_cast<std::size_t>(entry.channel)] = entry.on;
    }
    if (std::count(contacts.begin(), contacts.end(), true) > 1) {
      return false;
    }
  }
  return true;
}

std::vector<int> SequencerTest::channels_switched_on(
    std::chrono::steady_clock::time_point from) const {
  std::vector<int> channels;
  for (const sim::RelaySwitch& entry : relays_->log()) {
    if (entry.time >= from && entry.on) {
      channels.push_back(entry.channel);
    }
  }
  return channels;
}

std::vector<Event> SequencerTest::events() const {
  return events_.wait_after(0, 0ms).events;
}

std::vector<Event> SequencerTest::events_of(const std::string& type) const {
  std::vector<Event> out;
  for (const Event& event : events()) {
    if (event.type == type) {
      out.push_back(event);
    }
  }
  return out;
}

}  // namespace horizon::daemon::testing
