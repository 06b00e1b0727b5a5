#include "pipeline_options.hpp"

namespace horizon::cli {

void add_horizon_method_option(CLI::App& command, std::string& name) {
  command
      .add_option("--horizon-method", name,
                  "height_field (default: exact horizons in 16 directions of a height field "
                  "fitted to the normals, ridges and shadows) or ridges (the paper's sweeps "
                  "from the ridges, 8 directions); docs/pipeline.md")
      ->check(CLI::IsMember({"height_field", "ridges"}));
}

pipeline::HorizonParams::Method horizon_method(const std::string& name) {
  return name == "ridges" ? pipeline::HorizonParams::Method::ridges
                          : pipeline::HorizonParams::Method::height_field;
}

}  // namespace horizon::cli
