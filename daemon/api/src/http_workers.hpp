#pragma once

// The threads behind horizond's HTTP connections: a lane is a pool of handler
// threads with a bounded queue; the stream runner gives each event stream a
// thread of its own, up to a bound. The sockets stay on the I/O thread
// (http_connection.cpp); only complete requests reach these threads.

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <list>
#include <mutex>
#include <stop_token>
#include <thread>
#include <vector>

namespace horizon::daemon::api::wire {

class WorkerLane {
 public:
  WorkerLane(int threads, std::size_t max_queued);
  ~WorkerLane();
  WorkerLane(const WorkerLane&) = delete;
  WorkerLane& operator=(const WorkerLane&) = delete;

  // Queues `task` (which must not throw); false when the lane has as many
  // tasks running and waiting as its threads plus max_queued, or stopped, so
  // the caller can refuse the request at once.
  bool try_post(std::function<void()> task);
  // Lets running tasks finish, drops the queued ones, joins the threads.
  void stop();

 private:
  void work(std::stop_token stop);

  std::size_t capacity_;  // threads + max_queued
  std::mutex mutex_;      // guards queue_, in_flight_ and stopping_
  std::condition_variable_any ready_;
  std::deque<std::function<void()>> queue_;
  std::size_t in_flight_ = 0;  // queued or running
  bool stopping_ = false;
  std::vector<std::jthread> threads_;
};

class StreamRunner {
 public:
  explicit StreamRunner(int max_streams) : max_streams_(max_streams) {}
  ~StreamRunner();
  StreamRunner(const StreamRunner&) = delete;
  StreamRunner& operator=(const StreamRunner&) = delete;

  // A slot for one more stream; false when max_streams are open or reserved.
  bool try_reserve();
  // Gives back a reserved slot whose stream never started.
  void release();
  // Runs `body` on a thread of its own in a reserved slot, freed when it
  // returns. The stop source is the stream's: the connection requests stop
  // when its client goes away, stop() when the server stops.
  std::stop_source start(std::function<void(std::stop_token)> body);
  // Requests stop of every stream and joins their threads.
  void stop();

 private:
  void reap_finished();  // with mutex_ held

  int max_streams_;
  std::mutex mutex_;  // guards everything below
  int open_ = 0;      // reserved or running
  bool stopping_ = false;
  struct Running {
    std::jthread thread;
    bool finished = false;
  };
  std::list<Running> running_;
};

}  // namespace horizon::daemon::api::wire
