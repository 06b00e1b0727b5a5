#pragma once

// A progress bar on stderr for long offline jobs: redrawn in place on a
// terminal, one line per stage when stderr is a file or a pipe (CI logs).

#include <string>
#include <string_view>

namespace horizon::cli {

class ProgressBar {
 public:
  explicit ProgressBar(std::string task);
  ~ProgressBar();

  void update(std::string_view stage, double fraction);
  void finish();

 private:
  std::string task_;
  std::string last_stage_;
  bool interactive_;
  bool finished_ = false;
};

}  // namespace horizon::cli
