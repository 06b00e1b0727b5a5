#pragma once

// Clients a well-behaved HTTP library would never be: raw bytes on a loopback
// socket, sent as slowly as one likes, and crowds of them. The HTTP tests, the
// soak and the siege benchmark (tests/bench/http_siege.cpp) attack horizond
// with these.

#include <atomic>
#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

namespace horizon::testing {

class RawConnection {
 public:
  // Connects to 127.0.0.1:port; connected() says whether it did.
  explicit RawConnection(int port);
  ~RawConnection();
  RawConnection(RawConnection&& other) noexcept;
  RawConnection& operator=(RawConnection&& other) noexcept;
  RawConnection(const RawConnection&) = delete;
  RawConnection& operator=(const RawConnection&) = delete;

  bool connected() const { return fd_ >= 0; }
  // False when the peer has closed or reset the connection.
  bool send(std::string_view bytes);
  // Reads until the peer closes or `wait` passes; what arrived.
  std::string read_until_closed(std::chrono::milliseconds wait);
  // Reads one whole reply (head and Content-Length body) or until `wait`.
  std::string read_reply(std::chrono::milliseconds wait);
  // How long until the peer closes its side (read returns 0 or an error),
  // reading and dropping whatever arrives; nullopt when `wait` passes first.
  std::optional<std::chrono::milliseconds> time_until_closed(std::chrono::milliseconds wait);
  // Whether the peer sent something (or closed) within `wait`; reads nothing.
  bool answered_within(std::chrono::milliseconds wait) const;
  void close();

 private:
  int fd_ = -1;
  std::string pending_;  // read past the last reply
};

// One request on a fresh connection, the whole reply and how long it took
// (connect to last byte). An empty reply when nothing came within `wait`.
struct TimedReply {
  std::string text;
  std::chrono::microseconds took{0};
  int status() const;  // 0 when there is no status line
  std::string body() const;
};
TimedReply timed_request(int port, const std::string& request,
                         std::chrono::milliseconds wait = std::chrono::seconds(10));
// "GET /status" as curl would send it, on a fresh connection.
TimedReply timed_get(int port, const std::string& path,
                     std::chrono::milliseconds wait = std::chrono::seconds(10));
TimedReply timed_post(int port, const std::string& path, const std::string& body,
                      const std::string& token = "",
                      std::chrono::milliseconds wait = std::chrono::seconds(10));

// A crowd of slowloris clients: each opens a connection and sends the bytes
// of `request` one at a time every `interval`, reconnecting when the server
// closes it, until the crowd is destroyed. With interval 0 each sends nothing
// at all after connecting.
class SlowCrowd {
 public:
  SlowCrowd(int port, int clients, std::string request, std::chrono::milliseconds interval);
  ~SlowCrowd();
  SlowCrowd(const SlowCrowd&) = delete;
  SlowCrowd& operator=(const SlowCrowd&) = delete;

  // Connections the server closed (and the crowd reopened) so far.
  int closed_by_server() const { return closed_by_server_; }
  // Connections open now.
  int open() const { return open_; }
  // Waits until every client has had `rounds` turns (connected, or tried to,
  // and sent its next byte); false when `wait` passes first.
  bool wait_rounds(int rounds, std::chrono::milliseconds wait) const;

 private:
  void run(std::stop_token stop);

  int port_;
  int clients_;
  std::string request_;
  std::chrono::milliseconds interval_;
  std::atomic<int> closed_by_server_{0};
  std::atomic<int> open_{0};
  std::atomic<int> rounds_{0};
  std::jthread thread_;
};

// A slowloris head: a GET whose fields never end.
std::string endless_head();

}  // namespace horizon::testing
