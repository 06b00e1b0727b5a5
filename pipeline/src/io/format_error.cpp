#include "horizon/pipeline/io/format_error.hpp"

#include <utility>

namespace horizon::pipeline {
namespace {

std::string describe(const std::vector<FormatProblem>& problems) {
  std::string text;
  for (const auto& problem : problems) {
    if (!text.empty())
      text += "\n";
    text += problem.file + ": " + problem.message;
  }
  return text;
}

}  // namespace

FormatError::FormatError(std::vector<FormatProblem> problems)
    : std::runtime_error(describe(problems)), problems_(std::move(problems)) {}

}  // namespace horizon::pipeline
