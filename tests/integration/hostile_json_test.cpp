// horizond on a state directory holding a session whose session.json nests
// 100,000 deep or holds a number beyond a double's range (issue 14, defects 4
// and 5): it used to crash at every start (a crash loop under systemd) or
// refuse to start naming no file. It must start and serve; the session is
// merely unreadable.

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "api_client.hpp"
#include "daemon_process.hpp"

namespace horizon::integration {
namespace {

struct HostileCase {
  std::string name;
  std::string original;     // a piece of the tiny session's session.json...
  std::string replacement;  // ...and what replaces it
};

class HostileSessionInStateDir : public ::testing::TestWithParam<HostileCase> {};

std::string tiny_session_with(const HostileCase& change) {
  std::ifstream in(std::string(HORIZON_SOURCE_DIR) + "/tests/data/sessions/tiny/session.json");
  std::stringstream text;
  text << in.rdbuf();
  std::string manifest = text.str();
  const std::size_t at = manifest.find(change.original);
  if (at == std::string::npos)
    throw std::runtime_error("the tiny session has no " + change.original);
  return manifest.replace(at, change.original.size(), change.replacement);
}

TEST_P(HostileSessionInStateDir, HorizondStartsAndServes) {
  run_or_fail([&] {
    const ScratchDir dir("horizon-it-hostile-json");
    const RigFiles rig = write_rig(dir.path(), RigOptions{});
    // The tiny session's own id, so only its JSON is wrong.
    const fs::path session = rig.state_dir / "sessions" / "2026-12-14T103107-tiny";
    fs::create_directories(session);
    std::ofstream(session / "session.json") << tiny_session_with(GetParam());

    DaemonProcess daemon(rig);
    daemon.start();  // throws, with the daemon's output, if it exits instead
    const ApiClient api(rig.port);
    EXPECT_EQ(api.get("/status").status, 200) << daemon.output();
    EXPECT_EQ(daemon.stop(), 0) << daemon.output();
  });
}

INSTANTIATE_TEST_SUITE_P(
    Json, HostileSessionInStateDir,
    ::testing::Values(
        // A homography that is not a matrix is quoted in its message: that dump recursed.
        HostileCase{"nested_100000_deep", "\"geometry\": {",
                    "\"geometry\": {\"homography_px_to_mm\": " + std::string(100000, '[') +
                        std::string(100000, ']') + ","},
        HostileCase{"number_1e309", "\"gain\": 1.5", "\"gain\": 1e309"}),
    [](const ::testing::TestParamInfo<HostileCase>& param_info) { return param_info.param.name; });

}  // namespace
}  // namespace horizon::integration
