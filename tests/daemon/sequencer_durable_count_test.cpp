// Nothing is acknowledged before it is durable (issue 14, defect 9): a kill -9
// when /status said 5 images done left 3 on disk. Here the disk is slow on
// purpose: every image write waits for the test, which looks at the status
// and the events while the write is held, so the check is exact, not a race.

#include <gtest/gtest.h>

#include <condition_variable>
#include <memory>
#include <mutex>

#include "horizon/pipeline/io/sha256.hpp"
#include "sequencer_fixtures.hpp"

namespace horizon::daemon::testing {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

// Holds every image write of a session until the test lets it through, one
// at a time; other writes (session.json, lamps.json, the maps) pass.
class WriteGate {
 public:
  void hold(const fs::path& file) {
    const bool image = file.filename() == "dark.png" || file.parent_path().filename() == "target";
    if (!image) {
      return;
    }
    std::unique_lock lock(mutex_);
    const int mine = ++arrived_;
    changed_.notify_all();
    changed_.wait(lock, [&] { return released_ >= mine; });
  }
  // Waits (10 s at most) until write number `n` is held.
  bool wait_for_write(int n) {
    std::unique_lock lock(mutex_);
    return changed_.wait_for(lock, 10s, [&] { return arrived_ >= n; });
  }
  void release_one() {
    const std::lock_guard lock(mutex_);
    ++released_;
    changed_.notify_all();
  }
  void release_all() {
    const std::lock_guard lock(mutex_);
    released_ = 1 << 20;
    changed_.notify_all();
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  int arrived_ = 0;
  int released_ = 0;
};

// The session's own images (dark and targets) on disk whose sha256 is the
// one session.json on disk records: what survives a kill -9 now.
int durable_images(const fs::path& folder) {
  const nlohmann::json manifest = read_json(folder / "session.json");
  int count = 0;
  const auto counts = [&](const nlohmann::json& entry) {
    const fs::path file = folder / entry.at("file").get<std::string>();
    return fs::exists(file) && pipeline::sha256_file(file) == entry.at("sha256");
  };
  const nlohmann::json& images = manifest.at("images");
  const nlohmann::json dark = images.value("dark", nlohmann::json());
  if (dark.is_object() && dark.at("file") == "dark.png" && counts(dark)) {
    ++count;
  }
  const nlohmann::json targets = images.value("target", nlohmann::json::object());
  for (const auto& [lamp, entry] : targets.items()) {
    count += counts(entry) ? 1 : 0;
  }
  return count;
}

int most_images_done_reported(const std::vector<Event>& progress, const std::string& id) {
  int most = 0;
  for (const Event& event : progress) {
    if (event.data.value("id", "") == id) {
      most = std::max(most, event.data.value("images_done", 0));
    }
  }
  return most;
}

TEST_F(SequencerTest, NoImageIsCountedDoneBeforeItIsDurablyStored) {
  start();
  calibrate();
  // Shared with the hook, which the writer thread may still be in when the test ends.
  const auto gate = std::make_shared<WriteGate>();
  writer_->set_hook([gate](const fs::path& file) { gate->hold(file); });
  const std::shared_ptr<void> let_everything_through(nullptr,
                                                     [gate](void*) { gate->release_all(); });
  const std::string id = sequencer().start_capture("slow-disk");
  const fs::path folder = store_->session_folder(id);
  constexpr int kImages = 9;  // the dark frame and eight lamps
  for (int held = 1; held <= kImages; ++held) {
    ASSERT_TRUE(gate->wait_for_write(held)) << "image write " << held << " never came";
    // Image `held` is on its way to the disk, not there: held - 1 are.
    const int durable = durable_images(folder);
    EXPECT_EQ(durable, held - 1);
    EXPECT_EQ(sequencer().status().images_done, durable) << "while write " << held << " is held";
    EXPECT_LE(most_images_done_reported(events_of("progress"), id), durable)
        << "an event counted an image not yet stored (write " << held << " held)";
    gate->release_one();
  }
  wait_idle();
  EXPECT_EQ(store_->session(id).state, kComplete);
  EXPECT_EQ(durable_images(folder), kImages);
  EXPECT_EQ(most_images_done_reported(events_of("progress"), id), kImages);
}

TEST_F(SequencerTest, TheCountReachesEveryImageStoredWhenTheJobFailsLater) {
  start();
  calibrate();
  relays_->kill_lamp(channel_of("SE"));
  const std::string id = capture("dead-lamp");
  const SequencerStatus status = sequencer().status();
  ASSERT_TRUE(status.last_job);
  EXPECT_EQ(status.last_job->state, kFailed);
  // dark, N, NE, E: the last progress event before the end counts them all.
  EXPECT_EQ(durable_images(store_->session_folder(id)), 4);
  EXPECT_EQ(most_images_done_reported(events_of("progress"), id), 4);
}

}  // namespace
}  // namespace horizon::daemon::testing
