#include "routes_fixtures.hpp"

#include <gtest/gtest.h>

#include <thread>

#include "horizon/drivers/sim_rig.hpp"

namespace horizon::daemon::testing {

using namespace std::chrono_literals;
using nlohmann::json;

config::RigConfig small_sim_rig(const std::filesystem::path& dir) {
  config::RigConfig rig = drivers::default_sim_rig_config();
  auto& camera = std::get<config::SimCamera>(rig.camera.params);
  camera.width = 320;
  camera.height = 240;
  camera.latency_ms = 0.0;
  rig.camera.exposure_us = 2000.0;
  rig.timing.lamp_settle_ms = 10;
  rig.relays.params = config::SimRelays{(dir / "relays.state").string()};
  rig.state_dir = dir / "state";
  rig.api.port = 0;
  rig.capture.prompt_timeout_s = 60;
  return rig;
}

void RecordingNotifier::notify(const std::string& assignment) {
  const std::lock_guard lock(mutex_);
  messages_.push_back(assignment);
}

std::vector<std::string> RecordingNotifier::messages() const {
  const std::lock_guard lock(mutex_);
  return messages_;
}

DaemonUnderTest::DaemonUnderTest(const RigChange& change, DaemonOptions options) {
  config::RigConfig rig = small_sim_rig(dir_.path());
  if (change) {
    change(rig, dir_.path());
  }
  options.source = "test rig";
  options.port = 0;
  options.keep_alive = std::min(options.keep_alive, std::chrono::milliseconds(200));
  daemon_ = std::make_unique<Daemon>(std::move(rig), std::move(options));
  daemon_->start();
}

std::unique_ptr<httplib::Client> DaemonUnderTest::client() const {
  auto client = std::make_unique<httplib::Client>("127.0.0.1", port());
  client->set_connection_timeout(5);
  client->set_read_timeout(30);
  return client;
}

httplib::Result DaemonUnderTest::get(const std::string& path) const {
  return client()->Get(path.c_str());
}

httplib::Result DaemonUnderTest::post(const std::string& path, const std::string& body) const {
  return client()->Post(path.c_str(), body, "application/json");
}

httplib::Result DaemonUnderTest::del(const std::string& path) const {
  // An empty body with its length: the daemon refuses a DELETE without one.
  return client()->Delete(path.c_str(), httplib::Headers{{"Content-Length", "0"}});
}

json DaemonUnderTest::status() const {
  return body_of(get("/status"));
}

namespace {

bool ended(const json& sequencer, const std::string& id) {
  return sequencer["job"].is_null() && sequencer["last_job"].is_object() &&
         sequencer["last_job"]["id"] == id;
}

}  // namespace

std::uint64_t DaemonUnderTest::wait_for_prompt(const std::string& id,
                                               std::chrono::seconds timeout) const {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    const json sequencer = status()["sequencer"];
    if (sequencer["prompt"].is_object() && sequencer["id"] == id) {
      return sequencer["prompt"]["id"].get<std::uint64_t>();
    }
    if (ended(sequencer, id)) {
      return 0;
    }
    std::this_thread::sleep_for(5ms);
  }
  ADD_FAILURE() << "no prompt within " << timeout.count() << " s";
  return 0;
}

std::string DaemonUnderTest::finish_job(const std::string& id, std::chrono::seconds timeout) const {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    const json sequencer = status()["sequencer"];
    if (ended(sequencer, id)) {
      return sequencer["last_job"]["state"].get<std::string>();
    }
    if (sequencer["prompt"].is_object()) {
      post("/continue", json{{"prompt_id", sequencer["prompt"]["id"]}}.dump());
    }
    std::this_thread::sleep_for(5ms);
  }
  ADD_FAILURE() << "the job did not end within " << timeout.count() << " s";
  return "";
}

std::string DaemonUnderTest::calibrate() const {
  const httplib::Result started = post("/calibrations", R"({"name": "bench"})");
  EXPECT_EQ(started->status, 202) << started->body;
  const std::string id = body_of(started)["id"].get<std::string>();
  EXPECT_EQ(finish_job(id), "complete") << status().dump();
  return id;
}

std::string DaemonUnderTest::capture(const std::string& name) const {
  const httplib::Result started = post("/sessions", json{{"name", name}}.dump());
  EXPECT_EQ(started->status, 202) << started->body;
  const std::string id = body_of(started)["id"].get<std::string>();
  EXPECT_EQ(finish_job(id), "complete") << status().dump();
  return id;
}

json body_of(const httplib::Result& result) {
  if (!result) {
    ADD_FAILURE() << "no reply: " << httplib::to_string(result.error());
    return nullptr;
  }
  const json body = json::parse(result->body, nullptr, false);
  if (body.is_discarded()) {
    ADD_FAILURE() << "not JSON: " << result->body.substr(0, 200);
    return nullptr;
  }
  return body;
}

void expect_error(const httplib::Result& result, int status, const std::string& code) {
  ASSERT_TRUE(result) << httplib::to_string(result.error());
  EXPECT_EQ(result->status, status) << result->body;
  const json body = body_of(result);
  EXPECT_EQ(body["code"], code) << result->body;
  EXPECT_TRUE(body["message"].is_string() && !body["message"].get<std::string>().empty())
      << result->body;
}

}  // namespace horizon::daemon::testing
