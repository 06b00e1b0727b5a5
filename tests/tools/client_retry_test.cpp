// A GET whose connection horizond closes unread (a burst of connections from
// one address beyond its bound evicts it: docs/reliability.md) is sent once
// more; a POST never is, and a second loss is the technician's error.

#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <string>
#include <thread>

#include "horizon/client/daemon_client.hpp"

namespace horizon::client {
namespace {

// On 127.0.0.1: the first `unread` connections are closed as soon as their
// request has arrived, without a reply; every later one is answered 200 with
// {"state":"idle"}. Counts the connections.
class ClosingServer {
 public:
  explicit ClosingServer(int unread) : unread_(unread) {
    listener_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t length = sizeof address;
    EXPECT_EQ(::bind(listener_, reinterpret_cast<sockaddr*>(&address), length), 0);
    EXPECT_EQ(::listen(listener_, 8), 0);
    EXPECT_EQ(::getsockname(listener_, reinterpret_cast<sockaddr*>(&address), &length), 0);
    port_ = ntohs(address.sin_port);
    thread_ = std::thread([this] { serve(); });
  }
  ~ClosingServer() {
    ::shutdown(listener_, SHUT_RDWR);
    thread_.join();
    ::close(listener_);
  }

  std::string url() const { return "http://127.0.0.1:" + std::to_string(port_); }
  int connections() const { return connections_; }

 private:
  void serve() {
    for (;;) {
      const int connection = ::accept(listener_, nullptr, nullptr);
      if (connection < 0) {
        return;
      }
      const int number = ++connections_;
      char request[4096];
      const ssize_t got = ::recv(connection, request, sizeof request, 0);
      if (got > 0 && number > unread_) {
        const std::string body = R"({"state":"idle"})";
        const std::string reply =
            "HTTP/1.1 200 OK\r\nContent-Type: application/json\r\nConnection: close\r\n"
            "Content-Length: " +
            std::to_string(body.size()) + "\r\n\r\n" + body;
        EXPECT_EQ(::send(connection, reply.data(), reply.size(), MSG_NOSIGNAL),
                  static_cast<ssize_t>(reply.size()));
      }
      ::close(connection);
    }
  }

  int unread_;
  int listener_ = -1;
  int port_ = 0;
  std::atomic<int> connections_{0};
  std::thread thread_;
};

TEST(ClientRetry, AGetClosedUnreadIsSentOnceMore) {
  ClosingServer server(1);
  DaemonClient daemon(Endpoint{server.url(), ""});
  EXPECT_EQ(daemon.get("/status"), nlohmann::json({{"state", "idle"}}));
  EXPECT_EQ(server.connections(), 2);
}

TEST(ClientRetry, AGetClosedUnreadTwiceIsALostConnection) {
  ClosingServer server(2);
  DaemonClient daemon(Endpoint{server.url(), ""});
  try {
    daemon.get("/status");
    FAIL() << "no ClientError";
  } catch (const ClientError& error) {
    EXPECT_NE(std::string(error.what()).find("lost the connection to horizond at " + server.url()),
              std::string::npos)
        << error.what();
  }
  EXPECT_EQ(server.connections(), 2);
}

TEST(ClientRetry, APostIsNeverSentTwice) {
  ClosingServer server(1);
  DaemonClient daemon(Endpoint{server.url(), ""});
  EXPECT_THROW(daemon.post("/cancel"), ClientError);
  EXPECT_EQ(server.connections(), 1);
}

}  // namespace
}  // namespace horizon::client
