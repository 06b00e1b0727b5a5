#pragma once

#include <string>

#include "horizon/config/rig_config.hpp"

namespace horizon::config {

// One paragraph for a person: the bench's name, its backends and which relay
// channel drives which lamp; for `horizon check-config` and start-up logs.
std::string summarize(const RigConfig& rig);

}  // namespace horizon::config
