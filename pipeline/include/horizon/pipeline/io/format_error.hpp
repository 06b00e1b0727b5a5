#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "horizon/pipeline/io/session.hpp"

namespace horizon::pipeline {

// A malformed session or maps folder; what() names every file and problem.
class FormatError : public std::runtime_error {
 public:
  explicit FormatError(std::vector<FormatProblem> problems);
  const std::vector<FormatProblem>& problems() const { return problems_; }

 private:
  std::vector<FormatProblem> problems_;
};

}  // namespace horizon::pipeline
