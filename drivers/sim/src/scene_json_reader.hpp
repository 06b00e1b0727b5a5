#pragma once

// Internal: typed access to a JSON object that names the JSON path in errors.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "horizon/sim/scene.hpp"

namespace horizon::sim::detail {

class Reader {
 public:
  Reader(const nlohmann::json& json, std::string path);

  bool has(const std::string& key) const;
  double number(const std::string& key, std::optional<double> fallback = {}) const;
  int integer(const std::string& key, std::optional<int> fallback = {}) const;
  bool boolean(const std::string& key, bool fallback) const;
  std::string text(const std::string& key, std::optional<std::string> fallback = {}) const;
  cv::Point2d point(const std::string& key, std::optional<cv::Point2d> fallback = {}) const;
  cv::Size2d size(const std::string& key, std::optional<cv::Size2d> fallback = {}) const;
  cv::Rect2d rect(const std::string& key) const;  // [x_min, y_min, width, height]
  std::vector<cv::Point2d> points(const std::string& key) const;
  Reader child(const std::string& key) const;
  std::vector<Reader> children(const std::string& key) const;  // an optional array
  [[noreturn]] void fail(const std::string& key, const std::string& message) const;

 private:
  const nlohmann::json& at(const std::string& key) const;
  std::vector<double> numbers(const std::string& key, std::size_t count) const;

  const nlohmann::json* json_;
  std::string path_;
};

HeightImage read_height_image(const Reader& in, const std::filesystem::path& base_dir);

}  // namespace horizon::sim::detail
