// A misspelt key must never be ignored: every object at every level of every
// example rejects a key it does not know, naming its full path.

#include <gtest/gtest.h>

#include "config_test_support.hpp"

namespace horizon::config::testing {
namespace {

using ::testing::ElementsAre;

struct ObjectSite {
  std::string pointer;  // JSON pointer of the object ("" is the top level)
  std::string path;     // the same in the notation of the messages
};

void collect_objects(const Json& value, const ObjectSite& site, std::vector<ObjectSite>& out) {
  if (value.is_object()) {
    out.push_back(site);
    for (const auto& [key, child] : value.items()) {
      collect_objects(
          child, {site.pointer + "/" + key, site.path.empty() ? key : site.path + "." + key}, out);
    }
  } else if (value.is_array()) {
    for (std::size_t i = 0; i < value.size(); ++i) {
      collect_objects(
          value[i],
          {site.pointer + "/" + std::to_string(i), site.path + "[" + std::to_string(i) + "]"}, out);
    }
  }
}

void expect_every_object_rejects_unknown_keys(const std::string& file_name) {
  std::vector<ObjectSite> sites;
  collect_objects(example(file_name), {"", ""}, sites);
  ASSERT_GT(sites.size(), 10u);
  for (const auto& site : sites) {
    const auto issues = issues_of(edited(file_name, {set(site.pointer + "/fovv", 1)}));
    const std::string path = site.path.empty() ? "fovv" : site.path + ".fovv";
    EXPECT_THAT(issues, ElementsAre(Issue(path, "unknown key"))) << "in " << file_name;
  }
}

TEST(UnknownKeys, RejectedInEveryObjectOfTheSimExample) {
  expect_every_object_rejects_unknown_keys("rig.sim.json");
}

TEST(UnknownKeys, RejectedInEveryObjectOfTheGpioExample) {
  expect_every_object_rejects_unknown_keys("rig.gpio-v4l2.json");
}

TEST(UnknownKeys, RejectedInEveryObjectOfTheUsbExample) {
  expect_every_object_rejects_unknown_keys("rig.usbrelay-libcamera.json");
}

TEST(UnknownKeys, MisspeltSimCameraKey) {
  EXPECT_THAT(issues_of(edited("rig.sim.json", {set("/camera/sim/fovv", 40)})),
              ElementsAre(Issue("camera.sim.fovv", "unknown key")));
}

TEST(UnknownKeys, BlockOfABackendThatHasNone) {
  // operator_input "sim" has no settings, so a "sim" block is simply unknown.
  EXPECT_THAT(issues_of(edited("rig.sim.json", {set("/operator_input/sim", Json::object())})),
              ElementsAre(Issue("operator_input.sim", "unknown key")));
}

TEST(UnknownKeys, GammaObjectRejectsOtherKeys) {
  EXPECT_THAT(
      issues_of(edited("rig.usbrelay-libcamera.json", {set("/camera/response/offset", 0.1)})),
      ElementsAre(Issue("camera.response.offset", "unknown key")));
}

}  // namespace
}  // namespace horizon::config::testing
