#pragma once

#include "horizon/config/rig_config.hpp"
#include "issues.hpp"
#include "wording.hpp"

namespace horizon::config {

// Reads a whole rig config; the result is meaningful only if no issue was added.
RigConfig read_rig(const Json& root, Issues& issues);

}  // namespace horizon::config
