#include "sequencer_image_writer.hpp"

namespace horizon::daemon {

ImageWriter::ImageWriter() {
  thread_ = std::jthread([this](std::stop_token stop) { run(stop); });
}

ImageWriter::~ImageWriter() {
  {
    std::unique_lock lock(mutex_);
    changed_.wait(lock, [&] { return queue_.empty() && !writing_; });
  }
  thread_.request_stop();
  changed_.notify_all();
}

void ImageWriter::rethrow_failure() {
  if (failure_) {
    std::rethrow_exception(failure_);
  }
}

void ImageWriter::submit(std::function<void()> write) {
  {
    const std::lock_guard lock(mutex_);
    rethrow_failure();
    queue_.push_back(std::move(write));
  }
  changed_.notify_all();
}

void ImageWriter::drain() {
  std::unique_lock lock(mutex_);
  changed_.wait(lock, [&] { return queue_.empty() && !writing_; });
  rethrow_failure();
}

void ImageWriter::rethrow_if_failed() {
  const std::lock_guard lock(mutex_);
  rethrow_failure();
}

std::optional<std::chrono::steady_clock::time_point> ImageWriter::failed_at() {
  const std::lock_guard lock(mutex_);
  return failure_ ? std::optional(failed_at_) : std::nullopt;
}

void ImageWriter::run(std::stop_token stop) {
  std::unique_lock lock(mutex_);
  for (;;) {
    changed_.wait(lock, stop, [&] { return !queue_.empty(); });
    if (queue_.empty()) {
      return;  // stopped with nothing left to write
    }
    std::function<void()> write = std::move(queue_.front());
    queue_.pop_front();
    if (failure_) {
      changed_.notify_all();
      continue;  // nothing after a failed image is recorded
    }
    writing_ = true;
    lock.unlock();
    std::exception_ptr failed;
    auto failed_at = std::chrono::steady_clock::now();
    try {
      write();
    } catch (const StoreError& error) {
      failed = std::current_exception();
      failed_at = error.when();
    } catch (...) {
      failed = std::current_exception();
      failed_at = std::chrono::steady_clock::now();
    }
    lock.lock();
    writing_ = false;
    if (failed && !failure_) {
      failure_ = failed;
      failed_at_ = failed_at;
    }
    changed_.notify_all();
  }
}

}  // namespace horizon::daemon
