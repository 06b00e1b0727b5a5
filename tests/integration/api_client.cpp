#include "api_client.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <sstream>

namespace horizon::integration {

namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

httplib::Client client_for(int port) {
  httplib::Client client("127.0.0.1", port);
  client.set_connection_timeout(2s);
  // A request that waits on a lamp would be a daemon bug; this bounds it.
  client.set_read_timeout(20s);
  client.set_write_timeout(20s);
  return client;
}

Reply reply_of(const httplib::Result& result) {
  Reply reply;
  if (!result) {
    reply.error = httplib::to_string(result.error());
    return reply;
  }
  reply.status = result->status;
  reply.body = result->body;
  reply.headers = result->headers;
  reply.json = nlohmann::json::parse(reply.body, nullptr, false);
  if (reply.json.is_discarded()) {
    reply.json = nullptr;
  }
  return reply;
}

int connect_loopback(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<std::uint16_t>(port));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (fd >= 0 && ::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

bool readable(int fd, std::chrono::milliseconds wait) {
  pollfd poll_fd{fd, POLLIN, 0};
  return ::poll(&poll_fd, 1, static_cast<int>(wait.count())) > 0;
}

int status_of(const std::string& text) {
  // "HTTP/1.1 413 Payload Too Large"
  const std::size_t space = text.find(' ');
  if (text.rfind("HTTP/", 0) != 0 || space == std::string::npos) {
    return 0;
  }
  return std::atoi(text.c_str() + space + 1);
}

}  // namespace

std::string Reply::code() const {
  return json.is_object() && json.contains("code") && json["code"].is_string()
             ? json["code"].get<std::string>()
             : "";
}

ApiClient::ApiClient(int port, std::string token) : port_(port), token_(std::move(token)) {}

httplib::Headers ApiClient::with_token(httplib::Headers headers) const {
  if (!token_.empty()) {
    headers.emplace("Authorization", "Bearer " + token_);
  }
  return headers;
}

Reply ApiClient::get(const std::string& path, const httplib::Headers& headers) const {
  httplib::Client client = client_for(port_);
  return reply_of(client.Get(path, headers));
}

Reply ApiClient::post(const std::string& path, const nlohmann::json& body,
                      const httplib::Headers& headers) const {
  return post_text(path, body.dump(), headers);
}

Reply ApiClient::post_text(const std::string& path, const std::string& body,
                           const httplib::Headers& headers) const {
  httplib::Client client = client_for(port_);
  return reply_of(client.Post(path, with_token(headers), body, "application/json"));
}

Reply ApiClient::del(const std::string& path, const httplib::Headers& headers) const {
  httplib::Client client = client_for(port_);
  // httplib sends no Content-Length on a DELETE without a body (nor does
  // curl); horizond wants one (see ApiRules.DeleteWithoutABodyNeedsNoContentLength).
  httplib::Headers sent = with_token(headers);
  sent.emplace("Content-Length", "0");
  return reply_of(client.Delete(path, sent));
}

RawReply raw_request(int port, const std::string& head, std::size_t body_bytes,
                     std::chrono::milliseconds wait) {
  RawReply reply;
  const int fd = connect_loopback(port);
  if (fd < 0) {
    return reply;
  }
  ::send(fd, head.data(), head.size(), MSG_NOSIGNAL);
  const std::string chunk(64 * 1024, 'x');
  std::size_t sent = 0;
  while (sent < body_bytes && !readable(fd, 0ms)) {
    const std::size_t size = std::min(chunk.size(), body_bytes - sent);
    const ssize_t wrote = ::send(fd, chunk.data(), size, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (wrote < 0 && errno != EAGAIN && errno != EWOULDBLOCK) {
      break;  // the server closed: its answer may be waiting
    }
    if (wrote < 0) {
      readable(fd, 10ms);  // the server stopped reading; it may be answering
      continue;
    }
    sent += static_cast<std::size_t>(wrote);
  }
  const Clock::time_point deadline = Clock::now() + wait;
  char buffer[4096];
  while (Clock::now() < deadline && readable(fd, 100ms)) {
    const ssize_t got = ::recv(fd, buffer, sizeof buffer, 0);
    if (got <= 0) {
      break;
    }
    reply.text.append(buffer, static_cast<std::size_t>(got));
  }
  ::close(fd);
  reply.status = status_of(reply.text);
  return reply;
}

EventStream::EventStream(int port, std::uint64_t after) : port_(port), client_("127.0.0.1", port) {
  client_.set_connection_timeout(2s);
  // Keep-alive comments come every 10 s; a silent minute is a dead stream.
  client_.set_read_timeout(60s);
  thread_ = std::thread([this, after] { follow(after); });
  // Events published before the daemon registered this stream would be
  // missed by "after=N" only if the daemon dropped them; wait for the
  // response headers so a test starts its job on a live stream.
  std::unique_lock lock(mutex_);
  changed_.wait_for(lock, 10s, [this] { return connected_ || ended_; });
}

EventStream::~EventStream() {
  {
    const std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  // stop() only reaches a request already on its socket: repeat until the
  // thread has left Get.
  for (;;) {
    client_.stop();
    std::unique_lock lock(mutex_);
    if (changed_.wait_for(lock, 20ms, [this] { return ended_; })) {
      break;
    }
  }
  thread_.join();
}

void EventStream::follow(std::uint64_t after) {
  const std::string path = "/events?after=" + std::to_string(after);
  client_.Get(
      path, httplib::Headers{{"Accept", "text/event-stream"}},
      [this](const httplib::Response&) {
        const std::lock_guard lock(mutex_);
        connected_ = true;
        changed_.notify_all();
        return !stopping_;
      },
      [this](const char* data, std::size_t length) {
        parse(data, length);
        const std::lock_guard lock(mutex_);
        return !stopping_;
      });
  const std::lock_guard lock(mutex_);
  ended_ = true;
  changed_.notify_all();
}

void EventStream::parse(const char* data, std::size_t length) {
  pending_.append(data, length);
  std::size_t newline = 0;
  while ((newline = pending_.find('\n')) != std::string::npos) {
    std::string line = pending_.substr(0, newline);
    pending_.erase(0, newline + 1);
    if (!line.empty() && line.back() == '\r') {
      line.pop_back();
    }
    if (line.empty()) {
      dispatch();
    } else if (line.rfind("id:", 0) == 0) {
      building_.id = std::stoull(line.substr(3));
    } else if (line.rfind("event:", 0) == 0) {
      building_.type = line.substr(line[6] == ' ' ? 7 : 6);
    } else if (line.rfind("data:", 0) == 0) {
      data_lines_ += line.substr(line.size() > 5 && line[5] == ' ' ? 6 : 5);
    }  // ": keep-alive" and unknown fields are ignored, as a browser does
  }
}

void EventStream::dispatch() {
  if (building_.type.empty() && data_lines_.empty()) {
    return;
  }
  building_.data = nlohmann::json::parse(data_lines_, nullptr, false);
  building_.received = Clock::now();
  {
    const std::lock_guard lock(mutex_);
    events_.push_back(building_);
    changed_.notify_all();
  }
  building_ = Event{};
  data_lines_.clear();
}

std::optional<Event> EventStream::next(const std::function<bool(const Event&)>& matches,
                                       std::chrono::milliseconds timeout, std::size_t* cursor) {
  std::size_t from = cursor ? *cursor : 0;
  const Clock::time_point deadline = Clock::now() + timeout;
  std::unique_lock lock(mutex_);
  for (;;) {
    for (; from < events_.size(); ++from) {
      if (matches(events_[from])) {
        if (cursor) {
          *cursor = from + 1;
        }
        return events_[from];
      }
    }
    if (cursor) {
      *cursor = from;
    }
    if (ended_ || changed_.wait_until(lock, deadline) == std::cv_status::timeout) {
      if (from == events_.size()) {
        return std::nullopt;
      }
    }
  }
}

std::vector<Event> EventStream::events() const {
  const std::lock_guard lock(mutex_);
  return events_;
}

std::size_t EventStream::mark() const {
  const std::lock_guard lock(mutex_);
  return events_.size();
}

std::string EventStream::describe() const {
  std::ostringstream text;
  const std::lock_guard lock(mutex_);
  for (const Event& event : events_) {
    text << "  " << event.id << " " << event.type << " " << event.data.dump() << "\n";
  }
  if (ended_) {
    text << "  (stream ended)\n";
  }
  return text.str();
}

}  // namespace horizon::integration
