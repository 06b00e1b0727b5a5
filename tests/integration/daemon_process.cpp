#include "daemon_process.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <httplib.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

extern char** environ;

namespace horizon::integration {

namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

constexpr int kTimedOut = -1000;

nlohmann::json read_json(const fs::path& file) {
  std::ifstream in(file);
  if (!in) {
    throw std::runtime_error("cannot read " + file.string());
  }
  return nlohmann::json::parse(in);
}

std::string read_text(const fs::path& file) {
  std::ifstream in(file);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void write_text(const fs::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::trunc);
  out << text;
  if (!out.flush()) {
    throw std::runtime_error("cannot write " + file.string());
  }
}

int exit_code_of(int status) {
  if (WIFEXITED(status)) {
    return WEXITSTATUS(status);
  }
  return WIFSIGNALED(status) ? -WTERMSIG(status) : kTimedOut;
}

// posix_spawn with stdout and stderr appended to `log`; returns the pid.
pid_t spawn(const std::vector<std::string>& argv, const fs::path& log) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(),
                                   O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  std::vector<char*> args;
  for (const std::string& arg : argv) {
    args.push_back(const_cast<char*>(arg.c_str()));
  }
  args.push_back(nullptr);
  pid_t pid = -1;
  const int error = posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (error != 0) {
    throw std::runtime_error("cannot start " + argv[0] + ": " + std::strerror(error));
  }
  return pid;
}

// Waits for `pid` up to `timeout`; the exit code, or nothing while it runs.
std::optional<int> wait_for_exit(pid_t pid, std::chrono::milliseconds timeout) {
  const Clock::time_point deadline = Clock::now() + timeout;
  for (;;) {
    int status = 0;
    const pid_t got = ::waitpid(pid, &status, WNOHANG);
    if (got == pid) {
      return exit_code_of(status);
    }
    if (got < 0 || Clock::now() >= deadline) {
      return std::nullopt;
    }
    std::this_thread::sleep_for(5ms);
  }
}

fs::path source_dir() {
  return HORIZON_SOURCE_DIR;
}

}  // namespace

fs::path horizond_binary() {
  return HORIZON_HORIZOND_BINARY;
}
fs::path horizon_binary() {
  return HORIZON_HORIZON_BINARY;
}

nlohmann::json sim_rig_json(const RigOptions& options, const RigFiles& files) {
  nlohmann::json rig = read_json(source_dir() / "config" / "rig.sim.json");
  rig["name"] = "integration test bench";
  nlohmann::json& sim = rig["camera"]["sim"];
  sim["width"] = options.width;
  sim["height"] = options.height;
  sim["seed"] = options.seed;
  sim["scene"] = options.scene;
  sim["latency_ms"] = options.latency_ms;
  rig["camera"]["exposure_us"] = options.exposure_us;
  rig["timing"]["lamp_settle_ms"] = options.settle_ms;
  rig["capture"]["frame_retries"] = options.frame_retries;
  if (options.relays_backend == "sim") {
    rig["relays"] = {{"backend", "sim"}, {"sim", {{"state_file", files.relay_state.string()}}}};
  } else {
    rig["relays"] = {{"backend", options.relays_backend},
                     {options.relays_backend, {{"channels", 8}}}};
  }
  rig["state_dir"] = files.state_dir.string();
  rig["api"] = {{"listen_address", "127.0.0.1"}, {"port", files.port}};
  if (!options.token_file.empty()) {
    rig["api"]["token_file"] = options.token_file;
  }
  rig["log_level"] = "info";
  return rig;
}

RigFiles write_rig(const fs::path& folder, const RigOptions& options) {
  RigFiles files;
  files.config = folder / "rig.json";
  files.state_dir = folder / "state";
  files.relay_state = folder / "relays.state";
  files.port = free_loopback_port();
  fs::create_directories(files.state_dir);
  write_text(files.config, sim_rig_json(options, files).dump(2) + "\n");
  return files;
}

int free_loopback_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  address.sin_port = 0;
  socklen_t length = sizeof address;
  if (fd < 0 || ::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length) != 0) {
    if (fd >= 0) {
      ::close(fd);
    }
    throw std::runtime_error("no free loopback port");
  }
  ::close(fd);
  return ntohs(address.sin_port);
}

std::vector<bool> relay_state(const fs::path& state_file) {
  std::ifstream in(state_file);
  if (!in) {
    return {};
  }
  try {
    return nlohmann::json::parse(in).at("channels").get<std::vector<bool>>();
  } catch (const std::exception&) {
    return {};  // caught between the daemon's write and rename: read again
  }
}

void write_relay_state(const fs::path& state_file, const std::vector<bool>& contacts) {
  const nlohmann::json state{{"format", "horizon-sim-relays/1"}, {"channels", contacts}};
  write_text(state_file, state.dump() + "\n");
}

bool wait_relay_on(const fs::path& state_file, int channel, std::chrono::milliseconds timeout) {
  const Clock::time_point deadline = Clock::now() + timeout;
  const auto index = static_cast<std::size_t>(channel);
  while (Clock::now() < deadline) {
    const std::vector<bool> contacts = relay_state(state_file);
    if (contacts.size() > index && contacts[index]) {
      return true;
    }
    std::this_thread::sleep_for(2ms);
  }
  return false;
}

namespace {

// /proc/PID/stat: "PID (COMM) STATE PPID ..."; COMM may hold spaces and
// parentheses, so the fields are read after its last ')'.
std::optional<std::pair<char, pid_t>> state_and_parent(pid_t pid) {
  const std::string stat = read_text(fs::path("/proc") / std::to_string(pid) / "stat");
  const auto close = stat.rfind(')');
  if (close == std::string::npos) {
    return std::nullopt;
  }
  std::istringstream fields(stat.substr(close + 1));
  char state = '?';
  pid_t parent = -1;
  fields >> state >> parent;
  return std::make_pair(state, parent);
}

}  // namespace

std::vector<pid_t> child_processes(pid_t pid) {
  std::vector<pid_t> children;
  std::error_code error;
  for (const fs::directory_entry& entry : fs::directory_iterator("/proc", error)) {
    const std::string name = entry.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) {
      continue;
    }
    const pid_t candidate = std::stoi(name);
    const auto found = state_and_parent(candidate);
    if (found && found->second == pid && found->first != 'Z') {
      children.push_back(candidate);
    }
  }
  return children;
}

bool process_ended(pid_t pid) {
  const auto found = state_and_parent(pid);
  return !found || found->first == 'Z' || found->first == 'X';
}

bool wait_process_ended(pid_t pid, std::chrono::milliseconds timeout) {
  const Clock::time_point deadline = Clock::now() + timeout;
  while (!process_ended(pid)) {
    if (Clock::now() >= deadline) {
      return false;
    }
    std::this_thread::sleep_for(1ms);
  }
  return true;
}

ProgramRun run_program(const std::vector<std::string>& argv, std::chrono::milliseconds timeout) {
  const ScratchDir scratch("horizon-it-run");
  const fs::path log = scratch.path() / "output.txt";
  const Clock::time_point start = Clock::now();
  const pid_t pid = spawn(argv, log);
  ProgramRun run;
  const std::optional<int> code = wait_for_exit(pid, timeout);
  if (code) {
    run.exit_code = *code;
  } else {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, nullptr, 0);
    run.exit_code = kTimedOut;
  }
  run.took = std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - start);
  run.output = read_text(log);
  return run;
}

DaemonProcess::DaemonProcess(RigFiles rig, std::vector<std::string> extra_args)
    : rig_(std::move(rig)), extra_args_(std::move(extra_args)) {
  log_file_ = rig_.config.parent_path() / "horizond.log";
}

DaemonProcess::~DaemonProcess() {
  if (pid_ > 0) {
    kill_hard();
  }
}

bool DaemonProcess::answers_status() const {
  httplib::Client client("127.0.0.1", rig_.port);
  client.set_connection_timeout(1s);
  client.set_read_timeout(2s);
  const httplib::Result result = client.Get("/status");
  return result && result->status == 200;
}

void DaemonProcess::start(std::chrono::milliseconds timeout) {
  if (pid_ > 0) {
    throw std::logic_error("horizond is already running");
  }
  std::vector<std::string> argv{horizond_binary().string(),
                                "--config",
                                rig_.config.string(),
                                "--state-dir",
                                rig_.state_dir.string(),
                                "--listen",
                                "127.0.0.1:" + std::to_string(rig_.port)};
  argv.insert(argv.end(), extra_args_.begin(), extra_args_.end());
  started_at_ = Clock::now();
  pid_ = spawn(argv, log_file_);
  const Clock::time_point deadline = started_at_ + timeout;
  while (Clock::now() < deadline) {
    if (const std::optional<int> code = wait_for_exit(pid_, 0ms)) {
      pid_ = -1;
      throw std::runtime_error("horizond exited with " + std::to_string(*code) +
                               " before it answered /status:\n" + output());
    }
    if (answers_status()) {
      return;
    }
    std::this_thread::sleep_for(20ms);
  }
  kill_hard();
  throw std::runtime_error("horizond did not answer /status on port " + std::to_string(rig_.port) +
                           " in time:\n" + output());
}

std::optional<int> DaemonProcess::wait_exit(std::chrono::milliseconds timeout) {
  const std::optional<int> code = wait_for_exit(pid_, timeout);
  if (code) {
    pid_ = -1;
  }
  return code;
}

int DaemonProcess::stop(std::chrono::milliseconds timeout) {
  if (pid_ <= 0) {
    throw std::logic_error("horizond is not running");
  }
  ::kill(pid_, SIGTERM);
  if (const std::optional<int> code = wait_exit(timeout)) {
    return *code;
  }
  kill_hard();
  return kTimedOut;
}

int DaemonProcess::kill_hard() {
  return kill_with(SIGKILL);
}

int DaemonProcess::kill_with(int signal) {
  if (pid_ <= 0) {
    throw std::logic_error("horizond is not running");
  }
  const pid_t guardian = guardian_pid();
  ::kill(pid_, signal);
  int status = 0;
  ::waitpid(pid_, &status, 0);
  pid_ = -1;
  if (guardian > 0) {
    wait_process_ended(guardian, 10s);
  }
  return exit_code_of(status);
}

pid_t DaemonProcess::guardian_pid() const {
  const std::vector<pid_t> children = pid_ > 0 ? child_processes(pid_) : std::vector<pid_t>{};
  return children.empty() ? -1 : children.front();
}

std::string DaemonProcess::output() const {
  return read_text(log_file_);
}

}  // namespace horizon::integration
