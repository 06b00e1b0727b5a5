#include <algorithm>
#include <filesystem>

#include "gpio_lines.hpp"

namespace horizon::drivers::gpio_detail {

std::vector<std::string> gpiochip_device_paths(const std::string& dir) {
  std::vector<std::string> paths;
  std::error_code error;
  for (const auto& entry : std::filesystem::directory_iterator(dir, error)) {
    if (entry.path().filename().string().starts_with("gpiochip")) {
      paths.push_back(entry.path().string());
    }
  }
  // gpiochip2 before gpiochip10: shorter names first, then in order.
  std::sort(paths.begin(), paths.end(), [](const std::string& a, const std::string& b) {
    return a.size() != b.size() ? a.size() < b.size() : a < b;
  });
  return paths;
}

}  // namespace horizon::drivers::gpio_detail
