#pragma once

// How much a capture will write, and the check that it fits before the first
// lamp is switched on (a disk that fills up mid-session fails it half-way).

#include <cstdint>
#include <filesystem>
#include <opencv2/core/types.hpp>
#include <string>

#include "horizon/daemon/store/file_system_seams.hpp"

namespace horizon::daemon {

struct SpaceMargin {
  double fraction = 0.10;             // of the estimate, for PNG overhead and manifests
  std::uintmax_t bytes = 16'000'000;  // fixed, for the file system's own bookkeeping
};

// Maps a capture's pipeline writes into the session's maps/ folder, in 16-bit
// planes: eight horizon maps, RGB normals, albedo and an RGB relit preview.
inline constexpr int kMapPlanes = 8 + 3 + 1 + 3;

// Bytes `images` 16-bit frames and `map_planes` 16-bit planes of `frame` size
// take uncompressed (PNG rarely does better on noisy frames), plus `margin`.
std::uintmax_t estimate_bytes(cv::Size frame, int images, int map_planes,
                              const SpaceMargin& margin);

// "61 MB" (decimal megabytes, rounded up so a need is never understated).
std::string megabytes_text(std::uintmax_t bytes);

// "48 kB", "2.1 MB", "61 MB" (decimal, one decimal between 1 and 10 MB):
// a need rounded up, what is free rounded down, so neither is overstated.
enum class Rounding { Up, Down };
std::string bytes_text(std::uintmax_t bytes, Rounding rounding);

// Throws StoreError(DiskFull) "needs 61 MB, 12 MB free on /var/lib/horizond"
// (prefixed with `what`) when fewer than `needed` bytes are free on `folder`.
void require_free_space(const FreeSpaceProbe& probe, const std::filesystem::path& folder,
                        std::uintmax_t needed, const std::string& what);

}  // namespace horizon::daemon
