#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace horizon::pipeline {

// One thing wrong with a session or maps folder, naming the file.
struct FormatProblem {
  enum class Kind {
    Malformed,   // the folder is broken: nothing may read it as it is
    Incomplete,  // a capture that has not finished lacks some images (state != complete)
  };
  std::string file;     // e.g. "target/N.png" or "session.json"
  std::string message;  // e.g. "sha256 mismatch: session.json says 3a5f.., the file's is 9f00.."
  Kind kind = Kind::Malformed;

  bool operator==(const FormatProblem&) const = default;
};

// A malformed session or maps folder; what() names every file and problem,
// one "file: message" per line.
class FormatError : public std::runtime_error {
 public:
  explicit FormatError(std::vector<FormatProblem> problems);
  const std::vector<FormatProblem>& problems() const { return problems_; }

 private:
  std::vector<FormatProblem> problems_;
};

}  // namespace horizon::pipeline
