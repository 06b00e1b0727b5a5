#pragma once

// Crash-safe file replacement: a reader sees the old file or the new one,
// never a half-written one, even across a power cut.

#include <filesystem>
#include <span>
#include <string_view>

namespace horizon::pipeline {

// Writes `bytes` to a temporary file in the same folder as `file`, fsyncs it,
// renames it over `file` and fsyncs the folder. The folder must exist. On
// failure the temporary file is removed, `file` is left as it was, and
// std::system_error is thrown naming `file`.
void write_file_atomically(const std::filesystem::path& file, std::span<const unsigned char> bytes);
void write_file_atomically(const std::filesystem::path& file, std::string_view bytes);

}  // namespace horizon::pipeline
