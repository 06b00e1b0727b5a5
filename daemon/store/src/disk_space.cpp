#include "horizon/daemon/store/disk_space.hpp"

#include <cmath>

#include "horizon/daemon/store/store_error.hpp"

namespace horizon::daemon {

std::uintmax_t estimate_bytes(cv::Size frame, int images, int map_planes,
                              const SpaceMargin& margin) {
  const auto plane =
      static_cast<std::uintmax_t>(frame.width) * static_cast<std::uintmax_t>(frame.height) * 2;
  const std::uintmax_t data = plane * static_cast<std::uintmax_t>(images + map_planes);
  const auto extra =
      static_cast<std::uintmax_t>(std::ceil(static_cast<double>(data) * margin.fraction));
  return data + extra + margin.bytes;
}

std::string megabytes_text(std::uintmax_t bytes) {
  return std::to_string((bytes + 999'999) / 1'000'000) + " MB";
}

std::string bytes_text(std::uintmax_t bytes, Rounding rounding) {
  const auto rounded = [&](double value) {
    return static_cast<long long>(rounding == Rounding::Up ? std::ceil(value) : std::floor(value));
  };
  const double value = static_cast<double>(bytes);
  if (bytes < 1'000'000) {
    return std::to_string(rounded(value / 1e3)) + " kB";
  }
  if (bytes < 10'000'000) {
    const long long tenths = rounded(value / 1e5);
    return std::to_string(tenths / 10) + "." + std::to_string(tenths % 10) + " MB";
  }
  return std::to_string(rounded(value / 1e6)) + " MB";
}

void require_free_space(const FreeSpaceProbe& probe, const std::filesystem::path& folder,
                        std::uintmax_t needed, const std::string& what) {
  const std::uintmax_t available = probe.available_bytes(folder);
  if (available >= needed)
    return;
  // Rounded down, so "needs 13 MB, 13 MB free" cannot happen.
  const std::string free_text = std::to_string(available / 1'000'000) + " MB";
  throw StoreError(StoreErrorCode::DiskFull, what + " needs " + megabytes_text(needed) + ", " +
                                                 free_text +
                                                 " free on the state directory's disk; free some "
                                                 "space (delete old sessions) and try again");
}

}  // namespace horizon::daemon
