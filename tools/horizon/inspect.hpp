#pragma once

// `horizon inspect`: what is in a session or maps folder, or everything wrong with it.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "horizon/pipeline/io/format_error.hpp"

namespace horizon::cli::inspect {

struct Output {
  std::ostream& out;
  bool as_json;
};

// Each returns the exit status: kExitOk when the folder is sound (and, for a
// session, complete).
int inspect_session(const std::filesystem::path& folder, const Output& output);
int inspect_maps(const std::filesystem::path& folder, const Output& output);

// Lists the problems (text: one "file: message" per line) and returns kExitFailure.
int report_problems(const std::filesystem::path& folder, const std::string& kind,
                    const std::vector<pipeline::FormatProblem>& problems, const Output& output);

// Shared formatting.
std::string fixed(double value, int decimals);
std::string matrix_text(const cv::Matx33d& matrix);
nlohmann::json problems_json(const std::vector<pipeline::FormatProblem>& problems);
void print_field(std::ostream& out, const std::string& label, const std::string& value);

}  // namespace horizon::cli::inspect
