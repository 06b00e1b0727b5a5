#include "progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <iostream>

namespace horizon::cli {
namespace {

constexpr int kBarWidth = 30;

std::string bar(double fraction) {
  const int filled = static_cast<int>(std::clamp(fraction, 0.0, 1.0) * kBarWidth + 0.5);
  return std::string(static_cast<size_t>(filled), '#') +
         std::string(static_cast<size_t>(kBarWidth - filled), '-');
}

}  // namespace

ProgressBar::ProgressBar(std::string task)
    : task_(std::move(task)), interactive_(isatty(STDERR_FILENO) != 0) {}

ProgressBar::~ProgressBar() {
  if (interactive_ && !finished_ && !last_stage_.empty())
    std::cerr << "\n";
}

void ProgressBar::update(std::string_view stage, double fraction) {
  const int percent = static_cast<int>(std::clamp(fraction, 0.0, 1.0) * 100.0 + 0.5);
  if (interactive_) {
    std::cerr << "\r" << task_ << " [" << bar(fraction) << "] " << percent << "% " << stage
              << "\033[K" << std::flush;
  } else if (stage != last_stage_) {
    std::cerr << task_ << ": " << stage << " (" << percent << "%)\n";
  }
  last_stage_ = stage;
}

void ProgressBar::finish() {
  if (interactive_ && !last_stage_.empty())
    std::cerr << "\n";
  finished_ = true;
}

}  // namespace horizon::cli
