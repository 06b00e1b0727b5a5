#pragma once

// Shared fixtures of the session store's tests: a scratch state directory,
// fakes for the store's file-system seams, a fixed clock, small images and a
// ready calibration set.

#include <chrono>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <opencv2/core.hpp>
#include <span>
#include <string>
#include <system_error>
#include <vector>

#include "horizon/daemon/store/session_store.hpp"
#include "scratch_dir.hpp"

namespace horizon::daemon::testing {

inline const cv::Size kFrame{16, 12};
inline const std::vector<std::string> kLamps{"N", "NE", "E", "SE", "S", "SW", "W", "NW"};

using horizon::testing::ScratchDir;

// Says whatever free space the test sets, and remembers where it was asked.
class FakeFreeSpace final : public FreeSpaceProbe {
 public:
  explicit FakeFreeSpace(std::uintmax_t bytes) : bytes_(bytes) {}
  std::uintmax_t available_bytes(const std::filesystem::path& folder) const override {
    asked_ = folder;
    return bytes_;
  }
  void set(std::uintmax_t bytes) { bytes_ = bytes; }
  const std::filesystem::path& asked() const { return asked_; }

 private:
  std::uintmax_t bytes_;
  mutable std::filesystem::path asked_;
};

// link(2) for real, unless told to fail the way another file system would.
class FakeHardLinker final : public HardLinker {
 public:
  std::error_code hard_link(const std::filesystem::path& existing,
                            const std::filesystem::path& link) const override;
  std::error_code fail_with;  // empty: link for real
  mutable int calls = 0;
};

// pipeline::write_file_atomically for real, unless the disk is "full": then
// every write fails with ENOSPC, as the real one does, before it creates
// anything. The disk fills up at the first write whose file `fills_at`
// accepts, and stays full until free_space(). A hook runs before every
// write too (on the writing thread), so a test can hold a write: a slow disk.
class FakeFileWriter final : public FileWriter {
 public:
  void write_atomically(const std::filesystem::path& file,
                        std::span<const unsigned char> bytes) const override;

  void fill_at(std::function<bool(const std::filesystem::path&)> fills_at);
  void fill_now();
  void free_space();
  bool full() const;
  void set_hook(std::function<void(const std::filesystem::path&)> hook);
  // The files written (not refused), in order.
  std::vector<std::filesystem::path> written() const;

 private:
  mutable std::mutex mutex_;
  mutable bool full_ = false;
  std::function<bool(const std::filesystem::path&)> fills_at_;
  std::function<void(const std::filesystem::path&)> hook_;
  mutable std::vector<std::filesystem::path> written_;
};

// A file named `name` (its last component), or one under a folder so named.
std::function<bool(const std::filesystem::path&)> file_named(const std::string& name);

struct Fakes {
  std::shared_ptr<FakeFreeSpace> space = std::make_shared<FakeFreeSpace>(1'000'000'000'000);
  std::shared_ptr<FakeHardLinker> links = std::make_shared<FakeHardLinker>();
  std::shared_ptr<FakeFileWriter> writer = std::make_shared<FakeFileWriter>();
  std::chrono::system_clock::time_point now =
      std::chrono::sys_days{std::chrono::year{2026} / 12 / 14} + std::chrono::hours{10} +
      std::chrono::minutes{31} + std::chrono::seconds{7};

  StoreOptions options();
};

// A 16-bit ramp with an offset, so that no two images are alike.
cv::Mat frame(int offset);

// A complete calibration set of kFrame images (white per lamp, dark,
// checkerboard), made current.
CalibrationInfo make_calibration(SessionStore& store);

// A request for a session of the eight standard lamps with checkerboard geometry.
NewSession session_request(const std::string& name = "small-objects");

// sha256 of every regular file under `folder`, by relative path.
std::map<std::string, std::string> file_hashes(const std::filesystem::path& folder);

// The message of the StoreError `action` throws (a test failure when none is thrown).
std::string error_message(const std::function<void()>& action);

nlohmann::json read_json(const std::filesystem::path& file);
void write_json(const std::filesystem::path& file, const nlohmann::json& document);
std::string read_text(const std::filesystem::path& file);
void write_text(const std::filesystem::path& file, const std::string& text);

}  // namespace horizon::daemon::testing
