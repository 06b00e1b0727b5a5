#pragma once

// One client connection of horizond's HTTP server, on the I/O thread: it reads
// a request under a total deadline, hands the complete request to a lane,
// writes the reply under a deadline of its own, and streams events from a
// stream thread. Every member is touched on the I/O thread only, except where
// a comment says otherwise.

#include <chrono>
#include <cstdint>
#include <list>
#include <map>
#include <memory>
#include <optional>
#include <stop_token>
#include <string>

#include "beast.hpp"
#include "http_wire.hpp"
#include "http_workers.hpp"

namespace horizon::daemon::api::wire {

namespace net = boost::asio;
using tcp = net::ip::tcp;
using Clock = std::chrono::steady_clock;

class Connection;

// The connections open now, for the bounds in all and per client. I/O thread only.
class ConnectionTable {
 public:
  ConnectionTable(int max_connections, int max_per_client)
      : max_connections_(max_connections), max_per_client_(max_per_client) {}

  // Makes room for a connection from `peer`: closes a connection already on
  // its way out (a refusal sent) or else the oldest one still receiving its
  // request (from that peer when its bound is reached); false when every
  // connection is busy with a reply or a stream.
  bool make_room(const net::ip::address& peer);
  void add(const std::shared_ptr<Connection>& connection);
  void remove(const Connection& connection);
  // Closes every connection (server stop).
  void close_all();
  std::size_t size() const { return open_.size(); }

 private:
  std::shared_ptr<Connection> oldest_evictable(const std::optional<net::ip::address>& peer) const;

  int max_connections_;
  int max_per_client_;
  std::list<std::shared_ptr<Connection>> open_;
  std::map<net::ip::address, int> per_client_;
};

// What every connection shares: the settings, the rules and routes, the
// threads, the table. Owned by the server; outlives every connection's I/O.
struct ServerCore {
  const HttpSettings& settings;
  const Rules& rules;
  const RouteTable& routes;
  net::io_context& io;
  WorkerLane& general;
  WorkerLane& priority;
  StreamRunner& streams;
  ConnectionTable& table;
  // Connections outside the table that only carry a refusal (I/O thread only).
  int lingering_refusals = 0;
};

class Connection : public std::enable_shared_from_this<Connection> {
 public:
  enum class Phase { receiving, processing, writing, streaming, closing };

  Connection(ServerCore& core, tcp::socket socket, net::ip::address peer);
  void start();
  // For a connection the table has no room for: sends `refusal` without
  // reading the request, lingers briefly, closes. Counted in
  // ServerCore::lingering_refusals until then.
  void refuse_at_once(const Refusal& refusal);
  // Closes the socket at once; pending operations end with an error.
  void close();

  Phase phase() const { return phase_; }
  Clock::time_point phase_since() const { return phase_since_; }
  const net::ip::address& peer() const { return peer_; }

 private:
  void enter(Phase phase);
  void arm_deadline(std::chrono::milliseconds after);
  void disarm_deadline();

  void read_head();
  void on_head(const boost::system::error_code& error);
  void read_body();
  void on_body(const boost::system::error_code& error);
  void dispatch();
  void run_on_lane(const RouteTable::Found& found, ApiRequest request);
  void start_stream(const StreamHandler& handler, ApiRequest request);
  void begin_streaming(StreamNext next);
  void watch_for_hang_up();
  void pump_stream(const StreamNext& next, std::stop_token stop);  // on the stream's thread
  void finish_stream();

  void send(Response response);
  void refuse(const Refusal& refusal);
  void on_sent(const boost::system::error_code& error, bool keep_alive);
  void linger_then_close();
  void drain();

  ServerCore& core_;
  tcp::socket socket_;
  net::ip::address peer_;
  net::steady_timer deadline_;
  bool timed_out_ = false;
  bool closed_ = false;
  bool outside_table_ = false;
  Phase phase_ = Phase::receiving;
  Clock::time_point phase_since_ = Clock::now();

  boost::beast::flat_buffer buffer_;
  std::optional<RequestParser> parser_;
  std::optional<Target> target_;
  std::optional<Response> response_;  // alive while it is written

  // An event stream's state.
  std::optional<http::response<http::empty_body>> stream_head_;
  std::optional<http::response_serializer<http::empty_body>> stream_serializer_;
  std::stop_source stream_stop_;  // thread-safe: the stream's thread reads it
  char hang_up_byte_ = 0;
};

}  // namespace horizon::daemon::api::wire
