#include "store_fixtures.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <fstream>
#include <sstream>

#include "horizon/daemon/store/store_error.hpp"
#include "horizon/pipeline/io/atomic_file.hpp"
#include "horizon/pipeline/io/directions.hpp"
#include "horizon/pipeline/io/sha256.hpp"

namespace horizon::daemon::testing {
namespace fs = std::filesystem;

std::error_code FakeHardLinker::hard_link(const fs::path& existing, const fs::path& link) const {
  ++calls;
  if (fail_with)
    return fail_with;
  if (::link(existing.c_str(), link.c_str()) == 0)
    return {};
  return {errno, std::generic_category()};
}

void FakeFileWriter::write_atomically(const fs::path& file,
                                      std::span<const unsigned char> bytes) const {
  std::function<void(const fs::path&)> hook;
  {
    const std::lock_guard lock(mutex_);
    if (!full_ && fills_at_ && fills_at_(file))
      full_ = true;
    if (full_)
      throw std::system_error(ENOSPC, std::generic_category(), "cannot write " + file.string());
    hook = hook_;
  }
  if (hook)
    hook(file);
  pipeline::write_file_atomically(file, bytes);
  const std::lock_guard lock(mutex_);
  written_.push_back(file);
}

void FakeFileWriter::fill_at(std::function<bool(const fs::path&)> fills_at) {
  const std::lock_guard lock(mutex_);
  fills_at_ = std::move(fills_at);
}

void FakeFileWriter::fill_now() {
  const std::lock_guard lock(mutex_);
  full_ = true;
}

void FakeFileWriter::free_space() {
  const std::lock_guard lock(mutex_);
  full_ = false;
  fills_at_ = {};
}

bool FakeFileWriter::full() const {
  const std::lock_guard lock(mutex_);
  return full_;
}

void FakeFileWriter::set_hook(std::function<void(const fs::path&)> hook) {
  const std::lock_guard lock(mutex_);
  hook_ = std::move(hook);
}

std::vector<fs::path> FakeFileWriter::written() const {
  const std::lock_guard lock(mutex_);
  return written_;
}

std::function<bool(const fs::path&)> file_named(const std::string& name) {
  return [name](const fs::path& file) {
    for (const auto& part : file)
      if (part == name)
        return true;
    return false;
  };
}

StoreOptions Fakes::options() {
  StoreOptions options;
  options.free_space = space;
  options.hard_linker = links;
  options.file_writer = writer;
  options.clock = [this] { return now; };
  return options;
}

cv::Mat frame(int offset) {
  cv::Mat image(kFrame, CV_16UC1);
  for (int row = 0; row < image.rows; ++row) {
    for (int col = 0; col < image.cols; ++col)
      image.at<std::uint16_t>(row, col) = static_cast<std::uint16_t>(offset + 97 * col + 331 * row);
  }
  return image;
}

CalibrationInfo make_calibration(SessionStore& store) {
  NewCalibration request;
  request.frame_size = kFrame;
  const CalibrationInfo created = store.create_calibration(request);
  int offset = 30000;
  for (const auto& direction : pipeline::kStandardDirections)
    store.write_calibration_image(created.id, ImageSlot::white(direction.name),
                                  frame(offset += 1000));
  store.write_calibration_image(created.id, ImageSlot::dark(), frame(100));
  store.write_calibration_image(created.id, ImageSlot::checkerboard(), frame(5000));
  store.complete_calibration(created.id, {{"board_found", true}});
  store.set_current_calibration(created.id);
  return store.calibration(created.id);
}

NewSession session_request(const std::string& name) {
  NewSession request;
  request.name = name;
  request.frame_size = kFrame;
  for (const auto& direction : pipeline::kStandardDirections) {
    const double azimuth = direction.azimuth_deg * CV_PI / 180.0;
    request.manifest.lamps.push_back(
        {direction.name,
         cv::Vec3d(std::round(495 * std::sin(azimuth)), std::round(495 * std::cos(azimuth)), 495),
         nlohmann::json::object()});
  }
  request.manifest.camera = {{pipeline::Response::Linear, 1.0}, 0.0, 20000, 1.0};
  request.manifest.geometry.checkerboard =
      pipeline::CheckerboardGeometry{pipeline::kDefaultCheckerboardFile, 3, 2, 4.0, ""};
  return request;
}

std::map<std::string, std::string> file_hashes(const fs::path& folder) {
  std::map<std::string, std::string> hashes;
  for (const auto& entry : fs::recursive_directory_iterator(folder)) {
    if (entry.is_regular_file())
      hashes[entry.path().lexically_relative(folder).string()] =
          pipeline::sha256_file(entry.path());
  }
  return hashes;
}

std::string error_message(const std::function<void()>& action) {
  try {
    action();
  } catch (const StoreError& error) {
    return error.what();
  }
  ADD_FAILURE() << "no StoreError was thrown";
  return "";
}

std::string read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void write_text(const fs::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out << text;
}

nlohmann::json read_json(const fs::path& file) {
  return nlohmann::json::parse(read_text(file));
}

void write_json(const fs::path& file, const nlohmann::json& document) {
  write_text(file, document.dump(2));
}

}  // namespace horizon::daemon::testing
