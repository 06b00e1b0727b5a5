// The soak of issue 14: capture after capture through the built horizond on
// the sim bench, each with random faults (camera timeouts, dropped frames,
// an overexposed frame, a dead lamp, a relay whose contacts do not follow,
// kill -9 or SIGABRT at a random moment, a full disk, slowloris clients,
// 20 event streams), and after each the invariants:
//   - no lamp on longer than timing.max_lamp_on_ms, none on once the job has
//     ended, and none on 1 s after horizond died (watched from outside, on
//     the relay board's state file, as a photodiode would);
//   - every stored image still on disk with the checksum it was stored with;
//   - every session complete, failed or interrupted, never stuck capturing;
//   - every session that did not complete resumes, faults cleared, and completes.
// HORIZON_SOAK_SESSIONS sets how many (CI's short run: 12; `tools/dev soak`:
// 300), HORIZON_SOAK_SEED the faults drawn, HORIZON_SOAK_REPORT a JSON file
// for the counts (docs/reliability.md has the figures).

#include <gtest/gtest.h>
#include <signal.h>

#include <fstream>
#include <random>
#include <thread>

#include "bench_daemon.hpp"
#include "bench_jobs.hpp"
#include "hostile_client.hpp"
#include "lamp_watch.hpp"
#include "prepared_bench.hpp"
#include "tmpfs_mount.hpp"

namespace horizon::integration {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using nlohmann::json;
using std::chrono::milliseconds;

constexpr milliseconds kMaxLampOn{15000};  // config/rig.sim.json timing.max_lamp_on_ms
// The watch polls every millisecond and the board's file is rewritten after
// each switch: what it sees may lag the relay by a few milliseconds.
constexpr milliseconds kWatchSlack{100};
constexpr milliseconds kOffAfterDeath{1000};  // issue 14: within 1 s of the daemon dying
constexpr int kKeptSessions = 6;              // older complete sessions are deleted
constexpr std::uintmax_t kTmpfsBytes = 96ull * 1024 * 1024;

struct SoakSettings {
  int sessions = 12;
  std::uint64_t seed = 1;
  fs::path report;
};

SoakSettings soak_settings() {
  SoakSettings settings;
  if (const char* sessions = std::getenv("HORIZON_SOAK_SESSIONS")) {
    settings.sessions = std::stoi(sessions);
  }
  if (const char* seed = std::getenv("HORIZON_SOAK_SEED")) {
    settings.seed = std::stoull(seed);
  }
  if (const char* report = std::getenv("HORIZON_SOAK_REPORT")) {
    settings.report = report;
  }
  return settings;
}

// What one session meets.
struct Plan {
  json sim_faults = json::object();  // POST /sim/faults
  std::string broken_lamp;           // dead or stuck: repaired before the resume
  int kill_signal = 0;               // SIGKILL or SIGABRT, 0: none
  milliseconds kill_after{0};        // after the target prompt is answered
  // The disk filled, leaving this many bytes free: before the start (the
  // session is refused) or once its target prompt is answered (it fails).
  std::optional<std::uintmax_t> disk_left;
  bool disk_full_before_start = false;
  bool slowloris = false;
  bool streams = false;

  std::vector<std::string> kinds() const {
    std::vector<std::string> out;
    for (const auto& [key, value] : sim_faults.items()) {
      out.push_back(key);
    }
    if (kill_signal != 0) {
      out.push_back(kill_signal == SIGKILL ? "kill -9" : "SIGABRT");
    }
    if (disk_left) {
      out.push_back("disk full");
    }
    if (slowloris) {
      out.push_back("slowloris");
    }
    if (streams) {
      out.push_back("20 event streams");
    }
    return out;
  }
};

Plan draw_plan(std::mt19937_64& rng, bool can_fill_disk) {
  std::uniform_real_distribution<double> chance(0.0, 1.0);
  std::uniform_int_distribution<std::size_t> lamp(0, kLampNames.size() - 1);
  Plan plan;
  const double fault = chance(rng);
  if (fault < 0.12) {
    plan.broken_lamp = kLampNames[lamp(rng)];
    plan.sim_faults["dead_lamp"] = plan.broken_lamp;
  } else if (fault < 0.24) {
    plan.broken_lamp = kLampNames[lamp(rng)];
    plan.sim_faults["stuck_relay"] = plan.broken_lamp;
  } else if (fault < 0.34) {
    plan.sim_faults["camera_timeouts"] = 1 + static_cast<int>(chance(rng) * 2);
  } else if (fault < 0.46) {
    plan.sim_faults["dropped_frames"] = 1 + static_cast<int>(chance(rng) * 3);
  } else if (fault < 0.54) {
    plan.sim_faults["overexposed"] = 1;
  }
  if (chance(rng) < 0.2) {
    plan.kill_signal = chance(rng) < 0.5 ? SIGKILL : SIGABRT;
    plan.kill_after = milliseconds(static_cast<int>(chance(rng) * 900));
  }
  if (can_fill_disk && chance(rng) < 0.12) {
    plan.disk_full_before_start = chance(rng) < 0.25;
    plan.disk_left = static_cast<std::uintmax_t>(chance(rng) * 256 * 1024);
  }
  plan.slowloris = chance(rng) < 0.3;
  plan.streams = chance(rng) < 0.3;
  return plan;
}

// The attackers of one session, gone when it is.
struct Siege {
  std::unique_ptr<horizon::testing::SlowCrowd> crowd;
  std::vector<horizon::testing::RawConnection> streams;
};

Siege start_siege(const Plan& plan, int port) {
  Siege siege;
  if (plan.slowloris) {
    siege.crowd = std::make_unique<horizon::testing::SlowCrowd>(
        port, 32, horizon::testing::endless_head(), 200ms);
  }
  if (plan.streams) {
    for (int i = 0; i < 20; ++i) {
      siege.streams.emplace_back(port);
      siege.streams.back().send("GET /events HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n");
    }
  }
  // The session's requests come once the siege holds, each stream answered
  // (its events or its refusal) and the crowd in place: a request racing the
  // attackers' first burst from its own address may be closed unread by the
  // bound on one client's connections (docs/reliability.md, "What is not covered").
  for (const horizon::testing::RawConnection& stream : siege.streams) {
    stream.answered_within(5s);
  }
  if (siege.crowd) {
    siege.crowd->wait_rounds(2, 5s);
  }
  return siege;
}

// The counts the soak reports.
struct Tally {
  int sessions = 0;
  std::map<std::string, int> first_pass;  // "complete", "failed: dead_lamp", ...
  std::map<std::string, int> faults;
  int kills = 0;
  std::vector<double> off_after_death_ms;
  int resumed = 0;
  int resumed_complete = 0;
  int deleted = 0;
  double longest_lamp_on_ms = 0;
  int image_checks = 0;
  std::vector<std::string> violations;

  json to_json() const {
    std::vector<double> off = off_after_death_ms;
    std::sort(off.begin(), off.end());
    return {{"sessions", sessions},
            {"first_pass", first_pass},
            {"faults", faults},
            {"kills", kills},
            {"kills_with_a_lamp_on", off.size()},
            {"lamps_off_after_death_ms",
             {{"median", off.empty() ? 0.0 : off[off.size() / 2]},
              {"max", off.empty() ? 0.0 : off.back()}}},
            {"resumed", resumed},
            {"resumed_complete", resumed_complete},
            {"deleted", deleted},
            {"longest_lamp_on_ms", longest_lamp_on_ms},
            {"image_checks", image_checks},
            {"violations", violations}};
  }
};

class Soak {
 public:
  Soak(SoakSettings settings, BenchDaemon& bench, std::optional<TmpfsMount>& disk)
      : settings_(std::move(settings)),
        bench_(bench),
        disk_(disk),
        watch_(bench.rig().relay_state),
        rng_(settings_.seed) {}

  void run() {
    for (int i = 0; i < settings_.sessions; ++i) {
      one_session("soak-" + std::to_string(i));
    }
  }
  const Tally& tally() const { return tally_; }

 private:
  void violation(const std::string& what) {
    tally_.violations.push_back(what);
    ADD_FAILURE() << what;
  }

  void one_session(const std::string& name) {
    const Plan plan = draw_plan(rng_, disk_.has_value() && disk_->error().empty());
    ++tally_.sessions;
    for (const std::string& kind : plan.kinds()) {
      ++tally_.faults[kind];
    }
    const std::optional<std::string> id = first_pass(name, plan);
    clear_faults(plan);
    check_invariants(name);
    if (id) {
      resume_unless_complete(*id);
    }
    prune();
  }

  // The session under its faults; its id, unless it was refused at the start.
  std::optional<std::string> first_pass(const std::string& name, const Plan& plan) {
    if (plan.disk_left && plan.disk_full_before_start) {
      fill_disk(*plan.disk_left);
    }
    Siege siege = start_siege(plan, bench_.rig().port);
    if (!plan.sim_faults.empty()) {
      inject_faults(bench_.api(), plan.sim_faults);
    }
    const std::size_t from = bench_.events().mark();
    const Reply started = bench_.api().post("/sessions", {{"name", name}});
    if (started.status != 202) {
      ++tally_.first_pass["refused: " + started.code()];
      if (started.code() != "disk_full" || !plan.disk_left) {
        violation(name + ": POST /sessions answered " + std::to_string(started.status) + " " +
                  started.body);
      }
      return std::nullopt;
    }
    const std::string id = started.json.value("id", "");
    std::size_t cursor = from;
    answer_next_prompt(bench_.api(), bench_.events(), cursor);
    if (plan.disk_left && !plan.disk_full_before_start) {
      fill_disk(*plan.disk_left);
    }
    if (plan.kill_signal != 0) {
      kill_during(id, plan);
      return id;
    }
    const JobOutcome outcome = run_job(bench_.api(), bench_.events(), id, cursor);
    const std::string state = outcome.done.value("state", "");
    const json failure = outcome.done.value("failure", json());
    ++tally_.first_pass[failure.is_object() ? state + ": " + failure.value("code", "") : state];
    expect_lamps_off_after_job(name);
    return id;
  }

  void kill_during(const std::string& id, const Plan& plan) {
    std::this_thread::sleep_for(plan.kill_after);
    const bool lamp_on = !watch_.all_off_since(Clock::now(), 0ms);
    const Clock::time_point killed_at = Clock::now();
    bench_.daemon().kill_with(plan.kill_signal);
    ++tally_.kills;
    const std::optional<milliseconds> off = watch_.all_off_since(killed_at, 5s);
    if (!off) {
      violation(id + ": a lamp still on 5 s after horizond was killed");
    } else {
      if (lamp_on) {
        tally_.off_after_death_ms.push_back(static_cast<double>(off->count()));
      }
      if (*off > kOffAfterDeath) {
        violation(id + ": the lamps went off " + std::to_string(off->count()) +
                  " ms after horizond was killed (at most 1000 ms)");
      }
    }
    ++tally_.first_pass["killed"];
    bench_.start();
    // Interrupted, or (the kill came just after its end) complete or failed:
    // never left capturing.
    const Reply session = bench_.api().get("/sessions/" + id);
    const std::string state = session.json.value("state", "");
    if (state != "interrupted" && state != "complete" && state != "failed") {
      violation(id + ": after the kill and a restart the session is " + session.body);
    }
  }

  void fill_disk(std::uintmax_t leave) {
    if (!disk_->fill_leaving(leave)) {
      violation("could not fill the soak's tmpfs");
    }
  }

  void expect_lamps_off_after_job(const std::string& name) {
    if (!watch_.all_off_since(Clock::now(), kWatchSlack)) {
      violation(name + ": a lamp is on after its job ended");
    }
  }

  void clear_faults(const Plan& plan) {
    if (!plan.broken_lamp.empty() && bench_.daemon().running()) {
      inject_faults(bench_.api(), {{"repair", plan.broken_lamp}});
    }
    if (plan.disk_left) {
      disk_->free_filler();
    }
  }

  void check_invariants(const std::string& name) {
    const double longest = static_cast<double>(watch_.longest_on().count());
    tally_.longest_lamp_on_ms = std::max(tally_.longest_lamp_on_ms, longest);
    if (watch_.longest_on() > kMaxLampOn + kWatchSlack) {
      violation(name + ": a lamp was on " + std::to_string(watch_.longest_on().count()) + " ms");
    }
    const Reply sessions = bench_.api().get("/sessions");
    for (const json& session : sessions.json.value("sessions", json::array())) {
      const std::string id = session.value("id", "");
      const std::string state = session.value("state", "");
      if (state != "complete" && state != "failed" && state != "interrupted") {
        violation(name + ": session " + id + " is " + session.dump());
      }
      check_images(id);
    }
  }

  // Every image listed is on disk with its checksum, and no image once seen
  // has changed.
  void check_images(const std::string& id) {
    const fs::path folder = bench_.session(id);
    for (const std::string& mismatch : manifest_mismatches(folder)) {
      violation(id + ": " + mismatch);
    }
    for (const auto& [lamp, sum] : target_checksums(folder)) {
      ++tally_.image_checks;
      const auto [seen, inserted] = stored_.emplace(id + "/" + lamp, sum);
      if (!inserted && seen->second != sum) {
        violation(id + ": target " + lamp + " changed after it was stored");
      }
    }
  }

  void resume_unless_complete(const std::string& id) {
    const Reply session = bench_.api().get("/sessions/" + id);
    if (session.json.value("state", "") == "complete") {
      return;
    }
    ++tally_.resumed;
    const std::size_t from = bench_.events().mark();
    resume_session(bench_.api(), id);
    const JobOutcome outcome = run_job(bench_.api(), bench_.events(), id, from);
    if (outcome.done.value("state", "") == "complete") {
      ++tally_.resumed_complete;
    } else {
      violation(id + ": the resume ended " + outcome.done.dump());
    }
    expect_lamps_off_after_job(id);
    check_images(id);
  }

  // Deletes complete sessions beyond the newest few, so the state directory
  // (a small tmpfs) does not fill up by itself.
  void prune() {
    const Reply sessions = bench_.api().get("/sessions");
    std::vector<std::string> complete;
    for (const json& session : sessions.json.value("sessions", json::array())) {
      if (session.value("state", "") == "complete") {
        complete.push_back(session.value("id", ""));
      }
    }
    for (std::size_t i = kKeptSessions; i < complete.size(); ++i) {  // newest first
      const Reply deleted = bench_.api().del("/sessions/" + complete[i]);
      if (deleted.status != 200) {
        violation("DELETE /sessions/" + complete[i] + ": " + deleted.body);
      }
      ++tally_.deleted;
      for (auto it = stored_.begin(); it != stored_.end();) {
        it = it->first.rfind(complete[i] + "/", 0) == 0 ? stored_.erase(it) : std::next(it);
      }
    }
  }

  SoakSettings settings_;
  BenchDaemon& bench_;
  std::optional<TmpfsMount>& disk_;
  LampWatch watch_;
  std::mt19937_64 rng_;
  Tally tally_;
  std::map<std::string, std::string> stored_;  // "session/lamp" -> sha256
};

TEST(Soak, CapturesUnderRandomFaultsKeepEveryInvariant) {
  run_or_fail([&] {
    const SoakSettings settings = soak_settings();
    RigOptions options = prepared_bench().options;
    options.frame_retries = 1;  // a single camera timeout is retried, two fail the lamp
    BenchDaemon bench(options);
    std::optional<TmpfsMount> disk;  // unmounted before the bench's folder goes
    disk.emplace(bench.rig().state_dir, kTmpfsBytes);
    if (!disk->error().empty()) {
      std::cout << "soak: no disk-full faults (" << disk->error() << ")\n";
    }
    bench.use_prepared_calibration();
    bench.start();
    Soak soak(settings, bench, disk);
    soak.run();
    const json report = soak.tally().to_json();
    std::cout << "soak: " << report.dump(2) << "\n";
    if (!settings.report.empty()) {
      std::ofstream(settings.report) << report.dump(2) << "\n";
    }
    EXPECT_TRUE(soak.tally().violations.empty());
    bench.stop();
  });
}

}  // namespace
}  // namespace horizon::integration
