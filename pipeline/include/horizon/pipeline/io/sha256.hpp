#pragma once

// SHA-256 as lower-case hex, the checksum session folders record for every image.

#include <cstddef>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>

namespace horizon::pipeline {

std::string sha256_hex(std::span<const unsigned char> bytes);
std::string sha256_hex(std::string_view bytes);

// The checksum of a file's bytes, read in chunks; throws std::system_error
// naming the file when it cannot be read.
std::string sha256_file(const std::filesystem::path& file);

// True for 64 lower-case hex digits, the only form the formats accept.
bool is_sha256_hex(std::string_view text);

}  // namespace horizon::pipeline
