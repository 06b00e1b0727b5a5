// The real horizond under a stand-in service manager: NOTIFY_SOCKET names a
// datagram socket this test binds, WATCHDOG_USEC asks for pings. READY=1
// comes first, STATUS= follows the sequencer, WATCHDOG=1 comes at about half
// the period, and SIGTERM during a capture ends with STOPPING=1, exit status
// 0 and the sim relay board (its state file) all off.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <httplib.h>
#include <netinet/in.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "horizon/sim/sim_relay_bank.hpp"
#include "store_fixtures.hpp"

extern char** environ;

namespace horizon::daemon::testing {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using nlohmann::json;

constexpr auto kWatchdogPeriod = 400ms;

struct Message {
  Clock::time_point time;
  std::string text;
};

class NotifySocket {
 public:
  explicit NotifySocket(const std::filesystem::path& path) : path_(path) {
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    path.string().copy(address.sun_path, sizeof address.sun_path - 1);
    bound_ = ::bind(fd_, reinterpret_cast<sockaddr*>(&address), sizeof address) == 0;
  }
  ~NotifySocket() { ::close(fd_); }
  bool bound() const { return bound_; }

  std::optional<Message> receive(std::chrono::milliseconds timeout) {
    timeval wait{static_cast<time_t>(timeout.count() / 1000),
                 static_cast<suseconds_t>((timeout.count() % 1000) * 1000)};
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &wait, sizeof wait);
    char buffer[4096];
    const ssize_t got = ::recv(fd_, buffer, sizeof buffer, 0);
    if (got <= 0) {
      return std::nullopt;
    }
    return Message{Clock::now(), std::string(buffer, static_cast<std::size_t>(got))};
  }

 private:
  std::filesystem::path path_;
  int fd_ = -1;
  bool bound_ = false;
};

int free_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof address);
  socklen_t length = sizeof address;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length);
  ::close(fd);
  return ntohs(address.sin_port);
}

// The repository's sim rig, small and fast, everything under `dir`.
std::filesystem::path write_rig(const std::filesystem::path& dir, int port) {
  std::ifstream in(std::string(HORIZON_SOURCE_DIR) + "/config/rig.sim.json");
  json rig = json::parse(in);
  rig["relays"]["sim"]["state_file"] = (dir / "relays.state").string();
  rig["camera"]["exposure_us"] = 2000;
  rig["camera"]["sim"]["width"] = 160;
  rig["camera"]["sim"]["height"] = 120;
  rig["camera"]["sim"]["latency_ms"] = 0;
  rig["timing"]["lamp_settle_ms"] = 10;
  rig["state_dir"] = (dir / "state").string();
  rig["api"]["port"] = port;
  rig["log_level"] = "warn";
  const std::filesystem::path file = dir / "rig.json";
  std::ofstream(file) << rig.dump(2);
  return file;
}

pid_t spawn_horizond(const std::filesystem::path& rig, const std::filesystem::path& dir,
                     const std::filesystem::path& notify_socket) {
  std::vector<std::string> environment;
  for (char** variable = environ; *variable != nullptr; ++variable) {
    const std::string entry = *variable;
    if (entry.rfind("NOTIFY_SOCKET=", 0) != 0 && entry.rfind("WATCHDOG_", 0) != 0) {
      environment.push_back(entry);
    }
  }
  environment.push_back("NOTIFY_SOCKET=" + notify_socket.string());
  environment.push_back(
      "WATCHDOG_USEC=" +
      std::to_string(
          std::chrono::duration_cast<std::chrono::microseconds>(kWatchdogPeriod).count()));
  std::vector<char*> envp;
  for (std::string& entry : environment) {
    envp.push_back(entry.data());
  }
  envp.push_back(nullptr);
  std::string binary = HORIZOND_BINARY;
  std::string config_flag = "--config";
  std::string config = rig.string();
  std::vector<char*> argv{binary.data(), config_flag.data(), config.data(), nullptr};
  posix_spawn_file_actions_t files;
  posix_spawn_file_actions_init(&files);
  const std::string log = (dir / "horizond.log").string();
  posix_spawn_file_actions_addopen(&files, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT, 0644);
  posix_spawn_file_actions_adddup2(&files, STDOUT_FILENO, STDERR_FILENO);
  pid_t pid = -1;
  const int spawned = posix_spawn(&pid, binary.c_str(), &files, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&files);
  return spawned == 0 ? pid : -1;
}

std::optional<int> wait_exit(pid_t pid, std::chrono::seconds timeout) {
  const auto deadline = Clock::now() + timeout;
  while (Clock::now() < deadline) {
    int status = 0;
    if (::waitpid(pid, &status, WNOHANG) == pid) {
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    }
    std::this_thread::sleep_for(10ms);
  }
  ::kill(pid, SIGKILL);
  ::waitpid(pid, nullptr, 0);
  return std::nullopt;
}

std::string log_of(const std::filesystem::path& dir) {
  std::ifstream in(dir / "horizond.log");
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Receives until `until` says stop or `timeout` passes; returns what came.
template <typename Until>
std::vector<Message> collect(NotifySocket& socket, std::chrono::milliseconds timeout, Until until) {
  std::vector<Message> messages;
  const auto deadline = Clock::now() + timeout;
  while (Clock::now() < deadline) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
    std::optional<Message> message = socket.receive(std::max(left, 1ms));
    if (message) {
      messages.push_back(*message);
      if (until(*message)) {
        break;
      }
    }
  }
  return messages;
}

bool has(const std::vector<Message>& messages, const std::string& prefix) {
  return std::any_of(messages.begin(), messages.end(),
                     [&](const Message& m) { return m.text.rfind(prefix, 0) == 0; });
}

TEST(HorizondNotify, ReadyStatusWatchdogThenStoppingOnSigterm) {
  ScratchDir dir;
  NotifySocket socket(dir.path() / "notify");
  ASSERT_TRUE(socket.bound()) << "cannot bind " << (dir.path() / "notify");
  const int port = free_port();
  const pid_t pid = spawn_horizond(write_rig(dir.path(), port), dir.path(), dir.path() / "notify");
  ASSERT_GT(pid, 0);

  const std::optional<Message> first = socket.receive(30s);
  ASSERT_TRUE(first) << "no message from horizond: " << log_of(dir.path());
  EXPECT_EQ(first->text, "READY=1");

  // Idle: STATUS=idle and pings at about half the watchdog period.
  const std::vector<Message> idle = collect(socket, 1600ms, [](const Message&) { return false; });
  EXPECT_TRUE(has(idle, "STATUS=idle")) << idle.size();
  std::vector<Clock::time_point> pings;
  for (const Message& message : idle) {
    if (message.text == "WATCHDOG=1") {
      pings.push_back(message.time);
    }
  }
  // Every 200 ms over 1.6 s is 8; a loaded machine may delay some, never skip a period.
  EXPECT_GE(pings.size(), 4U);
  EXPECT_LE(pings.size(), 20U);
  for (std::size_t i = 1; i < pings.size(); ++i) {
    EXPECT_LT(pings[i] - pings[i - 1], kWatchdogPeriod) << "ping " << i;
  }

  // A calibration: STATUS follows the prompt, then the capture of a lamp.
  httplib::Client client("127.0.0.1", port);
  const httplib::Result started = client.Post("/calibrations", "{}", "application/json");
  ASSERT_TRUE(started) << log_of(dir.path());
  ASSERT_EQ(started->status, 202) << started->body;
  const auto waiting = collect(socket, 30s, [](const Message& m) {
    return m.text.rfind("STATUS=waiting_for_operator", 0) == 0;
  });
  ASSERT_TRUE(has(waiting, "STATUS=waiting_for_operator calibration"));
  ASSERT_EQ(client.Post("/continue", "{}", "application/json")->status, 200);
  const auto capturing = collect(
      socket, 30s, [](const Message& m) { return m.text.rfind("STATUS=capturing", 0) == 0; });
  ASSERT_TRUE(has(capturing, "STATUS=capturing calibration"));

  ASSERT_EQ(::kill(pid, SIGTERM), 0);
  const auto stopping =
      collect(socket, 30s, [](const Message& m) { return m.text == "STOPPING=1"; });
  EXPECT_TRUE(has(stopping, "STOPPING=1"));
  EXPECT_EQ(wait_exit(pid, 30s), 0) << log_of(dir.path());
  EXPECT_EQ(sim::read_relay_state(dir.path() / "relays.state"), std::vector<bool>(8, false));
}

TEST(HorizondNotify, AStartUpErrorIsOneLineNamingTheFileAndExitStatusOne) {
  ScratchDir dir;
  NotifySocket socket(dir.path() / "notify");
  std::ofstream(dir.path() / "rig.json") << "{\"format\": \"horizon-rig/1\"";
  const pid_t pid = spawn_horizond(dir.path() / "rig.json", dir.path(), dir.path() / "notify");
  ASSERT_GT(pid, 0);
  EXPECT_EQ(wait_exit(pid, 30s), 1);
  const std::string log = log_of(dir.path());
  EXPECT_NE(log.find((dir.path() / "rig.json").string()), std::string::npos) << log;
  EXPECT_FALSE(socket.receive(10ms)) << "a failed start must not claim READY";
}

}  // namespace
}  // namespace horizon::daemon::testing
