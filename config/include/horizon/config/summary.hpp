#pragma once

#include <string>

#include "horizon/config/rig_config.hpp"

namespace horizon::config {

// One paragraph for a person: the bench's name, its backends and which relay
// channel drives which lamp. Used by `horizon check-config` and at daemon start.
std::string summarize(const RigConfig& rig);

}  // namespace horizon::config
