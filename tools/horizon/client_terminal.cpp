#include "client_terminal.hpp"

#include <poll.h>
#include <unistd.h>

#include <csignal>
#include <iostream>

namespace horizon::cli {
namespace {

std::atomic<bool> interrupted_flag{false};
static_assert(std::atomic<bool>::is_always_lock_free, "set from a signal handler");

extern "C" void on_interrupt(int /*signal*/) {
  interrupted_flag.store(true);
}

struct sigaction previous_int;
struct sigaction previous_term;

}  // namespace

void BarDisplay::progress(const std::string& step, double fraction) {
  if (!bar_)
    bar_ = std::make_unique<ProgressBar>(task_);
  bar_->update(step, fraction);
}

void BarDisplay::line(const std::string& text) {
  if (bar_) {
    bar_->finish();
    bar_.reset();
  }
  if (!text.empty())
    std::cerr << text << "\n" << std::flush;
}

client::OperatorConsole::Answer StdinConsole::wait(std::chrono::milliseconds timeout) {
  pollfd input{STDIN_FILENO, POLLIN, 0};
  const int ready = poll(&input, 1, static_cast<int>(timeout.count()));
  if (ready <= 0)
    return Answer::Nothing;  // timeout, or Ctrl-C (EINTR)
  char buffer[256];
  const ssize_t got = read(STDIN_FILENO, buffer, sizeof buffer);
  if (got == 0 || (got < 0 && errno != EINTR && errno != EAGAIN))
    return Answer::Closed;
  for (ssize_t i = 0; i < got; ++i) {
    if (buffer[i] == '\n')
      return Answer::Continue;
  }
  return Answer::Nothing;
}

InterruptGuard::InterruptGuard() {
  interrupted_flag.store(false);
  struct sigaction action {};
  action.sa_handler = on_interrupt;
  sigemptyset(&action.sa_mask);
  // Once only: a second Ctrl-C ends the client even if the daemon never answers.
  action.sa_flags = SA_RESETHAND;
  sigaction(SIGINT, &action, &previous_int);
  sigaction(SIGTERM, &action, &previous_term);
}

InterruptGuard::~InterruptGuard() {
  sigaction(SIGINT, &previous_int, nullptr);
  sigaction(SIGTERM, &previous_term, nullptr);
}

const std::atomic<bool>& InterruptGuard::interrupted() const {
  return interrupted_flag;
}

void DaemonOptions::add_to(CLI::App& command) {
  command.add_option("--url", url,
                     "horizond's address (default: $HORIZON_URL, else http://127.0.0.1:8470)");
  command.add_option("--token-file", token_file,
                     "file holding the bearer token for POST and DELETE (default: "
                     "$HORIZON_TOKEN_FILE; needed when horizond listens beyond loopback)");
}

client::Endpoint DaemonOptions::endpoint() const {
  client::EndpointOptions options;
  if (!url.empty())
    options.url = url;
  if (!token_file.empty())
    options.token_file = token_file;
  return client::resolve_endpoint(options);
}

}  // namespace horizon::cli
