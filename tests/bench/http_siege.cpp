// http_siege: how fast a running horizond answers GET /status and POST /cancel
// while hostile clients hold it (issue 14; docs/reliability.md). Not a test:
// it prints figures, against whatever daemon listens on the port, so the same
// command measures any build.
//
//   http_siege PORT [SAMPLES] [TOKEN]
//
// For each scenario it starts the attackers, waits for them to be in place,
// then times SAMPLES (default 40) GET /status and as many POST /cancel
// (idempotent when idle), each on a fresh connection, and prints the median,
// 95th percentile and worst latency, and how many got no reply within 15 s.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "hostile_client.hpp"

namespace {

using namespace std::chrono_literals;
using horizon::testing::RawConnection;
using horizon::testing::SlowCrowd;

constexpr auto kGiveUp = 15s;

struct Figures {
  double median_ms = 0;
  double p95_ms = 0;
  double worst_ms = 0;
  int unanswered = 0;
};

Figures measure(int samples, const std::function<horizon::testing::TimedReply()>& request) {
  std::vector<double> took;
  Figures figures;
  for (int i = 0; i < samples; ++i) {
    const horizon::testing::TimedReply reply = request();
    if (reply.status() == 0) {
      ++figures.unanswered;
    }
    took.push_back(static_cast<double>(reply.took.count()) / 1000.0);
  }
  std::sort(took.begin(), took.end());
  figures.median_ms = took[took.size() / 2];
  figures.p95_ms = took[took.size() * 95 / 100];
  figures.worst_ms = took.back();
  return figures;
}

// Attackers that stay in place until destroyed.
using Siege = std::vector<std::shared_ptr<void>>;

struct Scenario {
  const char* name;
  std::function<Siege(int port)> start;
};

std::string body_request(std::size_t announced) {
  return "POST /continue HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n"
         "Content-Length: " +
         std::to_string(announced) + "\r\n\r\n" + std::string(announced, ' ');
}

// Opens `streams` event streams and keeps them, then keeps asking for more.
std::shared_ptr<void> stream_hammer(int port, int streams, int attempts_per_second) {
  struct Hammer {
    std::vector<RawConnection> open;
    std::jthread thread;
  };
  auto hammer = std::make_shared<Hammer>();
  for (int i = 0; i < streams; ++i) {
    hammer->open.emplace_back(port);
    hammer->open.back().send("GET /events HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n");
  }
  hammer->thread = std::jthread([port, attempts_per_second](std::stop_token stop) {
    std::vector<RawConnection> refused;
    while (!stop.stop_requested()) {
      refused.emplace_back(port);
      refused.back().send("GET /events HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n");
      if (refused.size() > 200) {
        refused.erase(refused.begin());
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1000 / attempts_per_second));
    }
  });
  return hammer;
}

std::vector<Scenario> scenarios() {
  return {
      {"nothing else", [](int) { return Siege{}; }},
      {"16 slow heads (1 byte/s)",
       [](int port) {
         return Siege{std::make_shared<SlowCrowd>(port, 16, horizon::testing::endless_head(), 1s)};
       }},
      {"64 slow heads (1 byte/s)",
       [](int port) {
         return Siege{std::make_shared<SlowCrowd>(port, 64, horizon::testing::endless_head(), 1s)};
       }},
      {"256 silent connections",
       [](int port) { return Siege{std::make_shared<SlowCrowd>(port, 256, "", 0ms)}; }},
      {"16 slow bodies (40 B at 1 byte/2 s)",
       [](int port) { return Siege{std::make_shared<SlowCrowd>(port, 16, body_request(40), 2s)}; }},
      {"8 streams + 30 more a second", [](int port) { return Siege{stream_hammer(port, 8, 30)}; }},
  };
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: http_siege PORT [SAMPLES] [TOKEN]\n");
    return 2;
  }
  const int port = std::atoi(argv[1]);
  const int samples = argc > 2 ? std::max(1, std::atoi(argv[2])) : 40;
  const std::string token = argc > 3 ? argv[3] : "";
  std::printf(
      "| while | GET /status median / p95 / worst (ms) | unanswered | POST /cancel "
      "median / p95 / worst (ms) | unanswered |\n|---|---|---|---|---|\n");
  for (const Scenario& scenario : scenarios()) {
    const Siege siege = scenario.start(port);
    std::this_thread::sleep_for(3s);  // the attackers connect and start sending
    const Figures status =
        measure(samples, [&] { return horizon::testing::timed_get(port, "/status", kGiveUp); });
    const Figures cancel = measure(samples, [&] {
      return horizon::testing::timed_post(port, "/cancel", "{}", token, kGiveUp);
    });
    std::printf("| %s | %.1f / %.1f / %.1f | %d/%d | %.1f / %.1f / %.1f | %d/%d |\n", scenario.name,
                status.median_ms, status.p95_ms, status.worst_ms, status.unanswered, samples,
                cancel.median_ms, cancel.p95_ms, cancel.worst_ms, cancel.unanswered, samples);
    std::fflush(stdout);
  }
  return 0;
}
