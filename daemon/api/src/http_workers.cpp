#include "http_workers.hpp"

namespace horizon::daemon::api::wire {

WorkerLane::WorkerLane(int threads, std::size_t max_queued)
    : capacity_(static_cast<std::size_t>(threads) + max_queued) {
  for (int i = 0; i < threads; ++i) {
    threads_.emplace_back([this](std::stop_token stop) { work(std::move(stop)); });
  }
}

WorkerLane::~WorkerLane() {
  stop();
}

bool WorkerLane::try_post(std::function<void()> task) {
  {
    const std::lock_guard lock(mutex_);
    if (stopping_ || in_flight_ >= capacity_) {
      return false;
    }
    queue_.push_back(std::move(task));
    ++in_flight_;
  }
  ready_.notify_one();
  return true;
}

void WorkerLane::stop() {
  std::deque<std::function<void()>> dropped;
  {
    const std::lock_guard lock(mutex_);
    stopping_ = true;
    dropped.swap(queue_);
  }
  for (std::jthread& thread : threads_) {
    thread.request_stop();
  }
  ready_.notify_all();
  threads_.clear();  // joins
}

void WorkerLane::work(std::stop_token stop) {
  for (;;) {
    std::function<void()> task;
    {
      std::unique_lock lock(mutex_);
      if (!ready_.wait(lock, stop, [this] { return !queue_.empty(); })) {
        return;
      }
      task = std::move(queue_.front());
      queue_.pop_front();
    }
    task();
    const std::lock_guard lock(mutex_);
    --in_flight_;
  }
}

StreamRunner::~StreamRunner() {
  stop();
}

bool StreamRunner::try_reserve() {
  const std::lock_guard lock(mutex_);
  if (stopping_ || open_ >= max_streams_) {
    return false;
  }
  ++open_;
  return true;
}

void StreamRunner::release() {
  const std::lock_guard lock(mutex_);
  --open_;
}

std::stop_source StreamRunner::start(std::function<void(std::stop_token)> body) {
  const std::lock_guard lock(mutex_);
  reap_finished();
  Running& running = running_.emplace_back();
  running.thread = std::jthread([this, &running, body = std::move(body)](std::stop_token stop) {
    body(stop);
    const std::lock_guard done(mutex_);
    running.finished = true;
    --open_;
  });
  std::stop_source source = running.thread.get_stop_source();
  if (stopping_) {
    source.request_stop();
  }
  return source;
}

void StreamRunner::stop() {
  std::list<Running> joining;
  {
    const std::lock_guard lock(mutex_);
    stopping_ = true;
    for (Running& running : running_) {
      running.thread.request_stop();
    }
    joining.swap(running_);
  }
  joining.clear();  // joins, outside the lock the threads take when they end
}

void StreamRunner::reap_finished() {
  running_.remove_if([](const Running& running) { return running.finished; });
}

}  // namespace horizon::daemon::api::wire
