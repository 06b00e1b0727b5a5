// Placeholder until the GPIO operator input backend lands (issue 6); replaced by it.
#include "horizon/drivers/gpio_backends.hpp"
#include "horizon/drivers/hardware_fault.hpp"

namespace horizon::drivers {

std::unique_ptr<OperatorInput> open_gpio_operator_input(
    const config::GpioOperatorInput& /*config*/) {
  throw HardwareFault(FaultCode::Unsupported, "the GPIO operator input backend is not built yet");
}

}  // namespace horizon::drivers
