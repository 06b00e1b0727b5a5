#include "horizon/config/rig_config.hpp"

#include <stdexcept>
#include <variant>

namespace horizon::config {

const Lamp& RigConfig::lamp(const std::string& lamp_name) const {
  for (const auto& candidate : lamps) {
    if (candidate.name == lamp_name)
      return candidate;
  }
  throw std::out_of_range("no lamp named '" + lamp_name + "' in rig config");
}

int relay_channel_count(const RelayConfig& relays) {
  if (const auto* gpio = std::get_if<GpioRelays>(&relays.params))
    return static_cast<int>(gpio->lines.size());
  if (const auto* usb = std::get_if<UsbHidRelays>(&relays.params))
    return usb->channels;
  return kSimRelayChannels;
}

}  // namespace horizon::config
