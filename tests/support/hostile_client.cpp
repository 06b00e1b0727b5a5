#include "hostile_client.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>

namespace horizon::testing {

namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

int connect_loopback(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    return -1;
  }
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<std::uint16_t>(port));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) {
    ::close(fd);
    return -1;
  }
  const int yes = 1;
  ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &yes, sizeof yes);
  return fd;
}

// Waits up to `wait` for `fd` to be readable; false on timeout.
bool readable(int fd, milliseconds wait) {
  pollfd poll_fd{fd, POLLIN, 0};
  return ::poll(&poll_fd, 1, static_cast<int>(std::max<long>(wait.count(), 0))) > 0;
}

// One read: the bytes, "" at end of stream or error, nullopt when none yet.
std::optional<std::string> read_some(int fd, milliseconds wait) {
  if (!readable(fd, wait)) {
    return std::nullopt;
  }
  char buffer[8192];
  const ssize_t got = ::recv(fd, buffer, sizeof buffer, 0);
  if (got <= 0) {
    return std::string{};
  }
  return std::string(buffer, static_cast<std::size_t>(got));
}

// The length of a complete reply at the start of `text` (head plus its
// Content-Length body), or 0 while it is incomplete.
std::size_t complete_reply_length(const std::string& text) {
  const std::size_t head_end = text.find("\r\n\r\n");
  if (head_end == std::string::npos) {
    return 0;
  }
  std::size_t length = 0;
  const std::string head = text.substr(0, head_end);
  std::string lower = head;
  for (char& c : lower) {
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  const std::size_t field = lower.find("\r\ncontent-length:");
  if (field != std::string::npos) {
    length = std::stoul(head.substr(field + 17));
  }
  const std::size_t total = head_end + 4 + length;
  return text.size() >= total ? total : 0;
}

}  // namespace

RawConnection::RawConnection(int port) : fd_(connect_loopback(port)) {}

RawConnection::~RawConnection() {
  close();
}

RawConnection::RawConnection(RawConnection&& other) noexcept
    : fd_(other.fd_), pending_(std::move(other.pending_)) {
  other.fd_ = -1;
}

RawConnection& RawConnection::operator=(RawConnection&& other) noexcept {
  if (this != &other) {
    close();
    fd_ = other.fd_;
    pending_ = std::move(other.pending_);
    other.fd_ = -1;
  }
  return *this;
}

bool RawConnection::send(std::string_view bytes) {
  if (fd_ < 0) {
    return false;
  }
  while (!bytes.empty()) {
    const ssize_t sent = ::send(fd_, bytes.data(), bytes.size(), MSG_NOSIGNAL);
    if (sent <= 0) {
      return false;
    }
    bytes.remove_prefix(static_cast<std::size_t>(sent));
  }
  return true;
}

std::string RawConnection::read_until_closed(milliseconds wait) {
  std::string out = std::move(pending_);
  pending_.clear();
  const auto end = Clock::now() + wait;
  while (fd_ >= 0) {
    const auto left = std::chrono::duration_cast<milliseconds>(end - Clock::now());
    const std::optional<std::string> got = read_some(fd_, left);
    if (!got || got->empty()) {
      break;
    }
    out += *got;
  }
  return out;
}

std::string RawConnection::read_reply(milliseconds wait) {
  const auto end = Clock::now() + wait;
  while (fd_ >= 0 && complete_reply_length(pending_) == 0) {
    const auto left = std::chrono::duration_cast<milliseconds>(end - Clock::now());
    const std::optional<std::string> got = read_some(fd_, left);
    if (!got || got->empty()) {
      break;
    }
    pending_ += *got;
  }
  const std::size_t length = complete_reply_length(pending_);
  std::string reply = length == 0 ? std::move(pending_) : pending_.substr(0, length);
  pending_ = length == 0 ? std::string{} : pending_.substr(length);
  return reply;
}

std::optional<milliseconds> RawConnection::time_until_closed(milliseconds wait) {
  const auto start = Clock::now();
  const auto end = start + wait;
  while (fd_ >= 0) {
    const auto left = std::chrono::duration_cast<milliseconds>(end - Clock::now());
    if (left.count() <= 0) {
      return std::nullopt;
    }
    const std::optional<std::string> got = read_some(fd_, left);
    if (!got) {
      return std::nullopt;
    }
    if (got->empty()) {
      return std::chrono::duration_cast<milliseconds>(Clock::now() - start);
    }
  }
  return milliseconds(0);
}

bool RawConnection::answered_within(milliseconds wait) const {
  if (fd_ < 0) {
    return false;
  }
  pollfd poll_fd{fd_, POLLIN, 0};
  return ::poll(&poll_fd, 1, static_cast<int>(wait.count())) > 0;
}

void RawConnection::close() {
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
}

int TimedReply::status() const {
  if (text.rfind("HTTP/1.", 0) != 0 || text.size() < 12) {
    return 0;
  }
  return std::stoi(text.substr(9, 3));
}

std::string TimedReply::body() const {
  const std::size_t head_end = text.find("\r\n\r\n");
  return head_end == std::string::npos ? std::string{} : text.substr(head_end + 4);
}

TimedReply timed_request(int port, const std::string& request, milliseconds wait) {
  const auto start = Clock::now();
  RawConnection connection(port);
  TimedReply reply;
  if (connection.connected() && connection.send(request)) {
    reply.text = connection.read_reply(wait);
  }
  reply.took = std::chrono::duration_cast<std::chrono::microseconds>(Clock::now() - start);
  return reply;
}

TimedReply timed_get(int port, const std::string& path, milliseconds wait) {
  return timed_request(port, "GET " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n", wait);
}

TimedReply timed_post(int port, const std::string& path, const std::string& body,
                      const std::string& token, milliseconds wait) {
  std::string request = "POST " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\n";
  if (!token.empty()) {
    request += "Authorization: Bearer " + token + "\r\n";
  }
  request += "Content-Type: application/json\r\nContent-Length: " + std::to_string(body.size()) +
             "\r\n\r\n" + body;
  return timed_request(port, request, wait);
}

SlowCrowd::SlowCrowd(int port, int clients, std::string request, milliseconds interval)
    : port_(port),
      clients_(clients),
      request_(std::move(request)),
      interval_(interval),
      thread_([this](std::stop_token stop) { run(std::move(stop)); }) {}

SlowCrowd::~SlowCrowd() {
  thread_.request_stop();
}

bool SlowCrowd::wait_rounds(int rounds, milliseconds wait) const {
  const auto deadline = std::chrono::steady_clock::now() + wait;
  while (rounds_ < rounds) {
    if (std::chrono::steady_clock::now() >= deadline) {
      return false;
    }
    std::this_thread::sleep_for(milliseconds(5));
  }
  return true;
}

void SlowCrowd::run(std::stop_token stop) {
  struct Client {
    int fd = -1;
    std::size_t sent = 0;
  };
  std::vector<Client> clients(static_cast<std::size_t>(clients_));
  const milliseconds tick = interval_.count() > 0 ? interval_ : milliseconds(50);
  while (!stop.stop_requested()) {
    int open = 0;
    for (Client& client : clients) {
      if (client.fd >= 0) {
        char sink[4096];
        const ssize_t got = ::recv(client.fd, sink, sizeof sink, MSG_DONTWAIT);
        const bool closed = got == 0 || (got < 0 && errno != EAGAIN && errno != EWOULDBLOCK);
        if (closed) {
          ::close(client.fd);
          client.fd = -1;
          ++closed_by_server_;
        }
      }
      if (client.fd < 0) {
        client = Client{connect_loopback(port_), 0};
      }
      if (client.fd >= 0 && interval_.count() > 0 && client.sent < request_.size()) {
        if (::send(client.fd, request_.data() + client.sent, 1, MSG_NOSIGNAL) == 1) {
          ++client.sent;
        }
      }
      open += client.fd >= 0 ? 1 : 0;
    }
    open_ = open;
    ++rounds_;
    std::this_thread::sleep_for(tick);
  }
  for (const Client& client : clients) {
    if (client.fd >= 0) {
      ::close(client.fd);
    }
  }
}

std::string endless_head() {
  std::string head = "GET /status HTTP/1.1\r\nHost: 127.0.0.1\r\n";
  for (int i = 0; i < 1000; ++i) {
    head += "X-Slow-" + std::to_string(i) + ": " + std::string(20, 'a') + "\r\n";
  }
  return head;
}

}  // namespace horizon::testing
