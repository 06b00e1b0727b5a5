#pragma once

// The daemon's eye on its lamp guardian (horizon/daemon/all_off/guardian.hpp):
// a thread of its own waits on the link, whose end reads end of file once the
// guardian is gone, and says so once.

#include <functional>
#include <stop_token>
#include <string>
#include <thread>

#include "horizon/daemon/all_off/guardian.hpp"

namespace horizon::daemon::app_detail {

class GuardianWatch {
 public:
  // Calls `on_lost` from the watch's thread, once, with how the guardian
  // ended ("was killed by signal 9 (Killed)"). `guardian` must outlive it.
  GuardianWatch(Guardian& guardian, std::function<void(const std::string& how)> on_lost);
  // Stops the thread (without calling on_lost).
  ~GuardianWatch();
  GuardianWatch(const GuardianWatch&) = delete;
  GuardianWatch& operator=(const GuardianWatch&) = delete;

 private:
  void run(const std::stop_token& stop);

  Guardian& guardian_;
  std::function<void(const std::string&)> on_lost_;
  int wake_ = -1;  // an eventfd: the destructor's stop
  std::jthread thread_;
};

}  // namespace horizon::daemon::app_detail
