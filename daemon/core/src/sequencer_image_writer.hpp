#pragma once

// Stores a job's images on a thread of its own, in the order they were taken,
// so that one image's PNG encoding, checksum and fsyncs overlap the next
// lamp's cooling, settle and exposure instead of adding to the capture's wall
// time (at 12 MP they take longer than a lamp's whole step).
//
// A write that fails stops the writer: later writes are skipped (nothing
// after a failed image is recorded) and the failure is rethrown by the next
// submit() or by drain(), so the job ends with the store's code.

#include <chrono>
#include <condition_variable>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <optional>
#include <stop_token>
#include <thread>

namespace horizon::daemon {

class ImageWriter {
 public:
  ImageWriter();
  // Finishes the queued writes (a captured image is never dropped), then stops.
  ~ImageWriter();
  ImageWriter(const ImageWriter&) = delete;
  ImageWriter& operator=(const ImageWriter&) = delete;

  // Queues one store write; first rethrows the failure of an earlier one.
  void submit(std::function<void()> write);
  // Waits until every queued write is done; rethrows the first failure.
  void drain();
  // Rethrows the failure of an earlier write, if any, without waiting.
  void rethrow_if_failed();
  // When the first write failed (the job's cause when it came first).
  std::optional<std::chrono::steady_clock::time_point> failed_at();

 private:
  void run(std::stop_token stop);
  void rethrow_failure();

  std::mutex mutex_;
  std::condition_variable_any changed_;
  std::deque<std::function<void()>> queue_;
  bool writing_ = false;
  std::exception_ptr failure_;
  std::chrono::steady_clock::time_point failed_at_;
  std::jthread thread_;  // last: it starts once everything above exists
};

}  // namespace horizon::daemon
