// Placeholder until the GPIO relay backend lands (issue 6); replaced by it.
#include "horizon/drivers/gpio_backends.hpp"
#include "horizon/drivers/hardware_fault.hpp"

namespace horizon::drivers {

std::unique_ptr<RelayBank> open_gpio_relay_bank(const config::GpioRelays& /*config*/) {
  throw HardwareFault(FaultCode::Unsupported, "the GPIO relay backend is not built yet");
}

}  // namespace horizon::drivers
