#include "horizon/config/load.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <system_error>

#include "json_text.hpp"
#include "rig.hpp"

namespace horizon::config {
namespace {

[[noreturn]] void fail_on_file(const std::filesystem::path& file, const std::string& reason) {
  throw ConfigError(file.string(), {{"", reason}});
}

std::string read_file_text(const std::filesystem::path& file) {
  std::error_code error;
  const auto status = std::filesystem::status(file, error);
  if (error && error != std::errc::no_such_file_or_directory)
    fail_on_file(file, "cannot read the rig config: " + error.message());
  if (!std::filesystem::exists(status))
    fail_on_file(file, "cannot read the rig config: no such file");
  if (std::filesystem::is_directory(status))
    fail_on_file(file, "cannot read the rig config: this is a directory, not a file");
  std::ifstream stream(file, std::ios::binary);
  if (!stream)
    fail_on_file(file, std::string("cannot read the rig config: ") + std::strerror(errno));
  std::ostringstream text;
  text << stream.rdbuf();
  if (stream.bad())
    fail_on_file(file, std::string("cannot read the rig config: ") + std::strerror(errno));
  return text.str();
}

}  // namespace

RigConfig parse_rig_config(const std::string& json_text, const std::string& source) {
  Issues issues;
  RigConfig rig;
  if (const auto root = parse_json_text(json_text, issues))
    rig = read_rig(*root, issues);
  if (!issues.empty())
    throw ConfigError(source, issues.take());
  return rig;
}

RigConfig load_rig_config(const std::filesystem::path& file) {
  return parse_rig_config(read_file_text(file), file.string());
}

}  // namespace horizon::config
