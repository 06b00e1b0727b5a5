#pragma once

// The sim operator controls: a "continue" button a test (or the demo) presses,
// and a door interlock it opens and closes.

#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <optional>

#include "horizon/drivers/operator_input.hpp"

namespace horizon::sim {

class SimOperatorInput final : public drivers::OperatorInput {
 public:
  // `interlock`: the door's state at start; nullopt: no interlock fitted.
  explicit SimOperatorInput(std::optional<bool> interlock_closed = std::nullopt);

  drivers::OperatorAnswer wait_for_continue(std::chrono::milliseconds timeout,
                                            std::stop_token cancel) override;
  std::optional<bool> interlock_closed() override;
  std::string describe() const override;

  void press_continue();
  // From now on every wait is answered at once, as if the operator stood ready.
  void answer_every_prompt(bool yes);
  void set_interlock(std::optional<bool> closed);

 private:
  mutable std::mutex mutex_;
  std::condition_variable_any pressed_;
  std::uint64_t presses_ = 0;
  bool answer_all_ = false;
  std::optional<bool> interlock_;
};

}  // namespace horizon::sim
