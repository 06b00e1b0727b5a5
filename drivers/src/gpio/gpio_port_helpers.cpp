// The chip-independent helpers of the libgpiod adapters (gpio_port.hpp).
#include <algorithm>
#include <filesystem>

#include "horizon/drivers/gpio/gpio_port.hpp"

namespace horizon::drivers {

std::vector<std::vector<std::size_t>> group_lines_by_settings(const GpioLineRequestConfig& config) {
  std::vector<std::vector<std::size_t>> groups;
  const auto same_settings = [&](std::size_t a, std::size_t b) {
    return config.active_low.at(a) == config.active_low.at(b) &&
           config.bias.at(a) == config.bias.at(b);
  };
  for (std::size_t i = 0; i < config.offsets.size(); ++i) {
    auto group = std::find_if(groups.begin(), groups.end(), [&](const auto& members) {
      return same_settings(members.front(), i);
    });
    if (group == groups.end()) {
      groups.push_back({i});
    } else {
      group->push_back(i);
    }
  }
  return groups;
}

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

}  // namespace horizon::drivers
