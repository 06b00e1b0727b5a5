// A fault mid-capture ends the job with its code: the session failed, every
// lamp off, and exactly the images taken before the fault recorded.

#include <gtest/gtest.h>

#include "sequencer_fixtures.hpp"

namespace horizon::daemon::testing {
namespace {

class SequencerFaultTest : public SequencerTest {
 protected:
  void SetUp() override {
    start();
    calibrate();
  }

  // Captures with `hook` before each frame (1: the dark frame, 2: lamp N, ...)
  // and checks the common outcome; returns the session.
  SessionInfo capture_with(std::function<void(int)> hook, const std::string& code) {
    camera_->set_hook(std::move(hook));
    const std::string id = capture();
    camera_->set_hook({});
    const SessionInfo info = store_->session(id);
    EXPECT_EQ(info.state, kFailed);
    EXPECT_TRUE(info.failure);
    if (info.failure) {
      EXPECT_EQ(info.failure->code, code) << info.failure->message;
    }
    EXPECT_TRUE(all_lamps_off());
    const std::vector<Event> faults = events_of("fault");
    EXPECT_FALSE(faults.empty());
    if (!faults.empty()) {
      EXPECT_EQ(faults.back().data.at("code"), code);
    }
    EXPECT_FALSE(std::filesystem::exists(store_->maps_folder(id)));
    return info;
  }

  // The captured images the session lists, and that only they are on disk.
  std::vector<std::string> recorded(const SessionInfo& info) {
    const pipeline::SessionManifest manifest = store_->session_manifest(info.id);
    std::vector<std::string> images;
    if (manifest.dark && manifest.dark->file == "dark.png") {
      images.push_back("dark");
    }
    for (const char* lamp : config::kLampNames) {
      const bool listed = manifest.target.count(lamp) > 0;
      EXPECT_EQ(listed,
                std::filesystem::exists(info.folder / "target" / (std::string(lamp) + ".png")))
          << lamp;
      if (listed) {
        images.push_back(lamp);
      }
    }
    return images;
  }
};

TEST_F(SequencerFaultTest, ACameraThatKeepsTimingOutFailsTheSession) {
  const int tries = fast_settings().capture.frame_retries + 1;
  const SessionInfo info = capture_with(
      [&](int frame) {
        if (frame == 3) {  // lamp NE: more timeouts in a row than the retries allow
          sim_camera_->inject_timeouts(tries);
        }
      },
      "camera_timeout");
  EXPECT_EQ(recorded(info), (std::vector<std::string>{"dark", "N"}));
  EXPECT_NE(info.failure->message.find("lamp NE"), std::string::npos) << info.failure->message;
}

TEST_F(SequencerFaultTest, ADeadLampIsNamed) {
  relays_->kill_lamp(channel_of("SE"));
  const SessionInfo info = capture_with({}, "lamp_not_lighting");
  EXPECT_EQ(recorded(info), (std::vector<std::string>{"dark", "N", "NE", "E"}));
  EXPECT_NE(info.failure->message.find("lamp SE"), std::string::npos) << info.failure->message;
  EXPECT_EQ(events_of("fault").back().data.at("lamp"), "SE");
}

TEST_F(SequencerFaultTest, ASaturatedImageFailsTheSession) {
  const SessionInfo info = capture_with(
      [&](int frame) {
        if (frame == 2) {
          sim_camera_->inject_overexposure(1, 64.0);
        }
      },
      "saturated");
  EXPECT_EQ(recorded(info), (std::vector<std::string>{"dark"}));
  EXPECT_NE(info.failure->message.find("lamp N"), std::string::npos) << info.failure->message;
}

TEST_F(SequencerFaultTest, ARelayBoardUnpluggedMidCaptureFailsTheSession) {
  // Pulled during the dark frame: the next lamp cannot be switched on.
  const SessionInfo info = capture_with(
      [&](int frame) {
        if (frame == 1) {
          relays_->unplug();
        }
      },
      "relay_fault");
  EXPECT_EQ(recorded(info), (std::vector<std::string>{"dark"}));
  EXPECT_NE(info.failure->message.find("lamp N"), std::string::npos) << info.failure->message;
}

}  // namespace
}  // namespace horizon::daemon::testing
