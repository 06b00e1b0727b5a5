#include "http_connection.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <future>

namespace horizon::daemon::api::wire {

namespace {

using boost::system::error_code;

// After a refusal the client may still be sending (a body it was told not to
// send): reading it away for a moment before closing lets the refusal arrive
// instead of being cut off by a reset.
constexpr std::chrono::milliseconds kLinger{1000};

std::chrono::milliseconds at_rate(std::size_t bytes, std::size_t bytes_per_second) {
  return std::chrono::milliseconds(bytes * 1000 / std::max<std::size_t>(bytes_per_second, 1));
}

bool is_hang_up(const error_code& error) {
  return error == http::error::end_of_stream || error == net::error::eof ||
         error == net::error::connection_reset || error == net::error::broken_pipe ||
         error == net::error::operation_aborted;
}

}  // namespace

bool ConnectionTable::make_room(const net::ip::address& peer) {
  const auto from_peer = per_client_.find(peer);
  if (from_peer != per_client_.end() && from_peer->second >= max_per_client_) {
    const auto victim = oldest_evictable(peer);
    if (!victim) {
      return false;
    }
    spdlog::debug("http: {} has {} connections: closing its oldest idle one", peer.to_string(),
                  from_peer->second);
    victim->close();
  }
  if (static_cast<int>(open_.size()) >= max_connections_) {
    const auto victim = oldest_evictable(std::nullopt);
    if (!victim) {
      return false;
    }
    spdlog::debug("http: {} connections open: closing the oldest idle one", open_.size());
    victim->close();
  }
  return true;
}

std::shared_ptr<Connection> ConnectionTable::oldest_evictable(
    const std::optional<net::ip::address>& peer) const {
  // A connection already closing (its refusal sent, lingering) goes first,
  // then the one that has waited longest for its request.
  const auto rank = [](const Connection& connection) {
    return connection.phase() == Connection::Phase::closing ? 0 : 1;
  };
  std::shared_ptr<Connection> oldest;
  for (const auto& connection : open_) {
    const Connection::Phase phase = connection->phase();
    if ((phase != Connection::Phase::receiving && phase != Connection::Phase::closing) ||
        (peer && connection->peer() != *peer)) {
      continue;
    }
    if (!oldest || rank(*connection) < rank(*oldest) ||
        (rank(*connection) == rank(*oldest) && connection->phase_since() < oldest->phase_since())) {
      oldest = connection;
    }
  }
  return oldest;
}

void ConnectionTable::add(const std::shared_ptr<Connection>& connection) {
  open_.push_back(connection);
  ++per_client_[connection->peer()];
}

void ConnectionTable::remove(const Connection& connection) {
  const auto found = std::find_if(open_.begin(), open_.end(),
                                  [&](const auto& open) { return open.get() == &connection; });
  if (found == open_.end()) {
    return;
  }
  const auto from_peer = per_client_.find(connection.peer());
  if (from_peer != per_client_.end() && --from_peer->second <= 0) {
    per_client_.erase(from_peer);
  }
  open_.erase(found);
}

void ConnectionTable::close_all() {
  const auto closing = open_;  // close() removes each from open_
  for (const auto& connection : closing) {
    connection->close();
  }
}

Connection::Connection(ServerCore& core, tcp::socket socket, net::ip::address peer)
    : core_(core),
      socket_(std::move(socket)),
      peer_(std::move(peer)),
      deadline_(core.io),
      buffer_(core.settings.max_header_bytes + core.settings.max_body_bytes + 4096) {}

void Connection::start() {
  read_head();
}

void Connection::refuse_at_once(const Refusal& refusal) {
  outside_table_ = true;
  ++core_.lingering_refusals;
  refuse(refusal);
}

void Connection::close() {
  if (closed_) {
    return;
  }
  const auto keep = shared_from_this();  // the table may hold the last reference
  closed_ = true;
  enter(Phase::closing);
  deadline_.cancel();
  error_code ignored;
  socket_.close(ignored);
  stream_stop_.request_stop();
  if (outside_table_) {
    --core_.lingering_refusals;
  } else {
    core_.table.remove(*this);
  }
}

void Connection::enter(Phase phase) {
  phase_ = phase;
  phase_since_ = Clock::now();
}

void Connection::arm_deadline(std::chrono::milliseconds after) {
  timed_out_ = false;
  deadline_.expires_after(after);
  deadline_.async_wait([weak = weak_from_this()](const error_code& error) {
    const auto self = weak.lock();
    if (error || !self || self->closed_) {
      return;
    }
    self->timed_out_ = true;
    if (self->phase_ == Phase::receiving) {
      error_code ignored;
      self->socket_.cancel(ignored);  // the read ends; on_head or on_body answers 408
    } else {
      self->close();  // a client that does not take its reply, or lingers
    }
  });
}

void Connection::disarm_deadline() {
  deadline_.cancel();
}

void Connection::read_head() {
  parser_.emplace();
  core_.rules.limit(*parser_);
  target_.reset();
  enter(Phase::receiving);
  // The head's deadline counts from the end of the previous reply, so an idle
  // keep-alive connection also ends after head_timeout.
  arm_deadline(core_.settings.head_timeout);
  http::async_read_header(
      socket_, buffer_, *parser_,
      [self = shared_from_this()](const error_code& error, std::size_t) { self->on_head(error); });
}

void Connection::on_head(const error_code& error) {
  if (closed_) {
    return;
  }
  if (error) {
    const bool started = parser_->got_some() || buffer_.size() > 0;
    if (timed_out_ && started) {
      refuse({"request_timeout", "the request's head did not arrive within " +
                                     std::to_string(core_.settings.head_timeout.count()) + " ms"});
    } else if (timed_out_ || is_hang_up(error)) {
      close();  // an idle connection, or a client that went away
    } else {
      refuse(refusal_of_parse_error(error));
    }
    return;
  }
  auto checked = core_.rules.check_head(*parser_);
  if (const Refusal* refused = std::get_if<Refusal>(&checked)) {
    refuse(*refused);
    return;
  }
  target_ = std::get<Target>(std::move(checked));
  if (parser_->is_done()) {
    dispatch();
  } else {
    read_body();
  }
}

void Connection::read_body() {
  const std::uint64_t length = parser_->content_length().value_or(0);
  arm_deadline(core_.settings.body_timeout +
               at_rate(length, core_.settings.min_body_bytes_per_second));
  const auto read = [self = shared_from_this()] {
    http::async_read(self->socket_, self->buffer_, *self->parser_,
                     [self](const error_code& error, std::size_t) { self->on_body(error); });
  };
  if (parser_->get().count(http::field::expect) == 0) {
    read();
    return;
  }
  // Expect: 100-continue (curl sends it for larger bodies): the head passed
  // every rule, so the client may send the body.
  static constexpr std::string_view kContinue = "HTTP/1.1 100 Continue\r\n\r\n";
  net::async_write(socket_, net::buffer(kContinue.data(), kContinue.size()),
                   [self = shared_from_this(), read](const error_code& error, std::size_t) {
                     if (error || self->closed_) {
                       self->close();
                     } else {
                       read();
                     }
                   });
}

void Connection::on_body(const error_code& error) {
  if (closed_) {
    return;
  }
  if (!error) {
    dispatch();
  } else if (timed_out_) {
    refuse({"request_timeout", "the request's body did not arrive in time (" +
                                   std::to_string(parser_->content_length().value_or(0)) +
                                   " bytes announced)"});
  } else if (is_hang_up(error)) {
    close();
  } else {
    refuse(refusal_of_parse_error(error));
  }
}

void Connection::dispatch() {
  disarm_deadline();
  enter(Phase::processing);
  const Target& target = *target_;
  std::optional<RouteTable::Found> found = core_.routes.find(target.method, target.path);
  if (!found) {
    refuse(no_route(target));
    return;
  }
  ApiRequest request = api_request(target, parser_->get(), std::move(found->captures),
                                   std::move(parser_->get().body()));
  if (found->stream != nullptr) {
    start_stream(*found->stream, std::move(request));
  } else {
    run_on_lane(*found, std::move(request));
  }
}

void Connection::run_on_lane(const RouteTable::Found& found, ApiRequest request) {
  WorkerLane& lane = found.lane == Lane::priority ? core_.priority : core_.general;
  const RouteHandler* handler = found.handler;  // the route table outlives every request
  const unsigned version = parser_->get().version();
  const bool keep_alive = parser_->get().keep_alive();
  auto task = [self = shared_from_this(), handler, request = std::move(request), version,
               keep_alive] {
    std::optional<Response> response;
    try {
      response = reply_response(run_handler(*handler, request), version, keep_alive);
    } catch (const std::exception& error) {
      spdlog::error("{} {}: the reply could not be built: {}", request.method, request.path,
                    error.what());
    }
    net::post(self->core_.io, [self, response = std::move(response)]() mutable {
      if (response) {
        self->send(std::move(*response));
      } else {
        self->refuse({"internal_error", "the reply could not be built"});
      }
    });
  };
  if (!lane.try_post(std::move(task))) {
    refuse({"overloaded", "the daemon has too many requests waiting; try again in a moment"});
  }
}

void Connection::start_stream(const StreamHandler& handler, ApiRequest request) {
  if (!core_.streams.try_reserve()) {
    refuse({"too_many_streams", "at most " + std::to_string(core_.settings.max_streams) +
                                    " event streams may be open at once; close one"});
    return;
  }
  const unsigned version = parser_->get().version();
  auto task = [self = shared_from_this(), &handler, request = std::move(request), version] {
    std::optional<StreamNext> next;
    std::optional<ApiReply> refused;
    try {
      next = handler(request);
    } catch (const ApiError& error) {
      refused = ApiReply::json({{"code", error.code()}, {"message", error.what()}}, error.status());
    } catch (const std::exception& error) {
      refused = ApiReply::json({{"code", "internal_error"}, {"message", error.what()}}, 500);
    }
    net::post(self->core_.io,
              [self, next = std::move(next), refused = std::move(refused), version]() mutable {
                if (next) {
                  self->begin_streaming(std::move(*next));
                  return;
                }
                self->core_.streams.release();
                self->send(reply_response(*refused, version, false));
              });
  };
  if (!core_.general.try_post(std::move(task))) {
    core_.streams.release();
    refuse({"overloaded", "the daemon has too many requests waiting; try again in a moment"});
  }
}

void Connection::begin_streaming(StreamNext next) {
  if (closed_) {
    core_.streams.release();
    return;
  }
  stream_head_.emplace(http::status::ok, parser_->get().version());
  stream_head_->set(http::field::content_type, "text/event-stream");
  stream_head_->set(http::field::cache_control, "no-cache");
  stream_head_->set("X-Accel-Buffering", "no");  // a reverse proxy must not buffer it
  stream_head_->keep_alive(false);
  stream_head_->chunked(true);
  stream_serializer_.emplace(*stream_head_);
  enter(Phase::streaming);
  arm_deadline(core_.settings.write_timeout);
  http::async_write_header(
      socket_, *stream_serializer_,
      [self = shared_from_this(), next = std::move(next)](const error_code& error, std::size_t) {
        if (error || self->closed_) {
          self->core_.streams.release();
          self->close();
          return;
        }
        self->disarm_deadline();
        self->watch_for_hang_up();
        self->stream_stop_ = self->core_.streams.start(
            [self, next](std::stop_token stop) { self->pump_stream(next, std::move(stop)); });
      });
}

void Connection::watch_for_hang_up() {
  // An event stream's client sends nothing more: the read ends when it hangs up.
  socket_.async_read_some(net::buffer(&hang_up_byte_, 1),
                          [self = shared_from_this()](const error_code&, std::size_t) {
                            self->stream_stop_.request_stop();
                            if (self->phase_ == Phase::closing) {
                              self->close();
                            }
                          });
}

void Connection::pump_stream(const StreamNext& next, std::stop_token stop) {
  for (;;) {
    std::optional<std::string> chunk;
    try {
      chunk = next(stop);
    } catch (const std::exception& error) {
      spdlog::error("event stream: {}", error.what());
    }
    if (!chunk || stop.stop_requested()) {
      break;
    }
    std::promise<bool> written;
    std::future<bool> done = written.get_future();
    net::post(core_.io, [self = shared_from_this(), text = std::move(*chunk),
                         written = std::move(written)]() mutable {
      if (self->closed_) {
        written.set_value(false);
        return;
      }
      auto data = std::make_shared<std::string>(std::move(text));
      self->arm_deadline(self->core_.settings.write_timeout +
                         at_rate(data->size(), self->core_.settings.min_write_bytes_per_second));
      net::async_write(
          self->socket_, http::make_chunk(net::buffer(*data)),
          [self, data, written = std::move(written)](const error_code& error, std::size_t) mutable {
            if (!self->closed_) {
              self->disarm_deadline();
            }
            written.set_value(!error && !self->closed_);
          });
    });
    bool ok = false;
    try {
      ok = done.get();
    } catch (const std::future_error&) {
      ok = false;  // the I/O thread stopped before it wrote the chunk
    }
    if (!ok) {
      break;
    }
  }
  net::post(core_.io, [self = shared_from_this()] { self->finish_stream(); });
}

void Connection::finish_stream() {
  if (closed_) {
    return;
  }
  enter(Phase::closing);
  arm_deadline(kLinger);
  net::async_write(socket_, http::make_chunk_last(),
                   [self = shared_from_this()](const error_code& error, std::size_t) {
                     if (error || self->closed_) {
                       self->close();
                       return;
                     }
                     // The hang-up watch still reads: it closes once the client does.
                     error_code ignored;
                     self->socket_.shutdown(tcp::socket::shutdown_send, ignored);
                   });
}

void Connection::send(Response response) {
  if (closed_) {
    return;
  }
  const bool keep_alive = response.keep_alive();
  response_ = std::move(response);
  enter(Phase::writing);
  arm_deadline(core_.settings.write_timeout +
               at_rate(response_->body().size(), core_.settings.min_write_bytes_per_second));
  http::async_write(socket_, *response_,
                    [self = shared_from_this(), keep_alive](const error_code& error, std::size_t) {
                      self->on_sent(error, keep_alive);
                    });
}

void Connection::refuse(const Refusal& refusal) {
  const unsigned version = parser_ && parser_->is_header_done() ? parser_->get().version() : 11;
  send(refusal_response(refusal, version));
}

void Connection::on_sent(const error_code& error, bool keep_alive) {
  if (closed_) {
    return;
  }
  response_.reset();
  if (error) {
    close();
  } else if (keep_alive) {
    read_head();
  } else {
    linger_then_close();
  }
}

void Connection::linger_then_close() {
  enter(Phase::closing);
  error_code ignored;
  socket_.shutdown(tcp::socket::shutdown_send, ignored);
  arm_deadline(kLinger);
  drain();
}

void Connection::drain() {
  // Reads whatever the client still sends until it closes its side or the
  // linger's deadline (armed once, in linger_then_close) passes.
  buffer_.clear();
  socket_.async_read_some(buffer_.prepare(4096),
                          [self = shared_from_this()](const error_code& error, std::size_t) {
                            if (error || self->closed_) {
                              self->close();
                            } else {
                              self->drain();
                            }
                          });
}

}  // namespace horizon::daemon::api::wire
