#pragma once

// Pipeline options shared by `horizon process` and `horizon eval`.

#include <CLI/CLI.hpp>
#include <string>

#include "horizon/pipeline/horizon.hpp"

namespace horizon::cli {

// --horizon-method height_field|ridges (docs/pipeline.md, stages 6 and 7),
// into `name`; horizon_method() turns the checked name into the method.
void add_horizon_method_option(CLI::App& command, std::string& name);
pipeline::HorizonParams::Method horizon_method(const std::string& name);

}  // namespace horizon::cli
