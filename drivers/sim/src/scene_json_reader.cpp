#include "scene_json_reader.hpp"

#include <cstdint>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>

namespace horizon::sim::detail {

Reader::Reader(const nlohmann::json& json, std::string path)
    : json_(&json), path_(std::move(path)) {
  if (!json.is_object()) {
    throw std::invalid_argument("scene" + path_ + ": expected an object");
  }
}

bool Reader::has(const std::string& key) const {
  return json_->contains(key);
}

void Reader::fail(const std::string& key, const std::string& message) const {
  throw std::invalid_argument("scene" + path_ + "." + key + ": " + message);
}

const nlohmann::json& Reader::at(const std::string& key) const {
  if (!has(key)) {
    fail(key, "missing");
  }
  return json_->at(key);
}

double Reader::number(const std::string& key, std::optional<double> fallback) const {
  if (!has(key) && fallback) {
    return *fallback;
  }
  const nlohmann::json& value = at(key);
  if (!value.is_number()) {
    fail(key, "expected a number");
  }
  return value.get<double>();
}

int Reader::integer(const std::string& key, std::optional<int> fallback) const {
  if (!has(key) && fallback) {
    return *fallback;
  }
  const nlohmann::json& value = at(key);
  if (!value.is_number_integer()) {
    fail(key, "expected an integer");
  }
  // get<int>() would wrap a larger one silently: 4294967299 layers made 3.
  using Limits = std::numeric_limits<int>;
  const bool fits = value.is_number_unsigned()
                        ? value.get<std::uint64_t>() <= static_cast<std::uint64_t>(Limits::max())
                        : value.get<std::int64_t>() >= Limits::min() &&
                              value.get<std::int64_t>() <= Limits::max();
  if (!fits) {
    fail(key, "expected an integer from " + std::to_string(Limits::min()) + " to " +
                  std::to_string(Limits::max()) + ", got " + value.dump());
  }
  return value.get<int>();
}

bool Reader::boolean(const std::string& key, bool fallback) const {
  if (!has(key)) {
    return fallback;
  }
  if (!at(key).is_boolean()) {
    fail(key, "expected true or false");
  }
  return at(key).get<bool>();
}

std::string Reader::text(const std::string& key, std::optional<std::string> fallback) const {
  if (!has(key) && fallback) {
    return *fallback;
  }
  if (!at(key).is_string()) {
    fail(key, "expected a string");
  }
  return at(key).get<std::string>();
}

std::vector<double> Reader::numbers(const std::string& key, std::size_t count) const {
  const nlohmann::json& value = at(key);
  if (!value.is_array() || value.size() != count) {
    fail(key, "expected an array of " + std::to_string(count) + " numbers");
  }
  std::vector<double> out;
  for (const nlohmann::json& item : value) {
    if (!item.is_number()) {
      fail(key, "expected an array of " + std::to_string(count) + " numbers");
    }
    out.push_back(item.get<double>());
  }
  return out;
}

cv::Point2d Reader::point(const std::string& key, std::optional<cv::Point2d> fallback) const {
  if (!has(key) && fallback) {
    return *fallback;
  }
  const std::vector<double> v = numbers(key, 2);
  return {v[0], v[1]};
}

cv::Size2d Reader::size(const std::string& key, std::optional<cv::Size2d> fallback) const {
  if (!has(key) && fallback) {
    return *fallback;
  }
  const std::vector<double> v = numbers(key, 2);
  if (v[0] <= 0.0 || v[1] <= 0.0) {
    fail(key, "sizes must be positive");
  }
  return {v[0], v[1]};
}

cv::Rect2d Reader::rect(const std::string& key) const {
  const std::vector<double> v = numbers(key, 4);
  return {v[0], v[1], v[2], v[3]};
}

std::vector<cv::Point2d> Reader::points(const std::string& key) const {
  const nlohmann::json& value = at(key);
  if (!value.is_array() || value.size() < 2) {
    fail(key, "expected an array of at least two [x, y] points");
  }
  std::vector<cv::Point2d> out;
  for (const nlohmann::json& item : value) {
    if (!item.is_array() || item.size() != 2 || !item[0].is_number() || !item[1].is_number()) {
      fail(key, "expected [x, y] points");
    }
    out.emplace_back(item[0].get<double>(), item[1].get<double>());
  }
  return out;
}

Reader Reader::child(const std::string& key) const {
  return Reader(at(key), path_ + "." + key);
}

std::vector<Reader> Reader::children(const std::string& key) const {
  std::vector<Reader> out;
  if (!has(key)) {
    return out;
  }
  const nlohmann::json& value = at(key);
  if (!value.is_array()) {
    fail(key, "expected an array");
  }
  for (std::size_t i = 0; i < value.size(); ++i) {
    out.emplace_back(value[i], path_ + "." + key + "[" + std::to_string(i) + "]");
  }
  return out;
}

HeightImage read_height_image(const Reader& in, const std::filesystem::path& base_dir) {
  const std::filesystem::path file = base_dir / in.text("file");
  // Not a device or a pipe, which could block the reader (a scene may come
  // from an API request: POST /sim/scene).
  std::error_code ignored;
  const std::filesystem::file_status status = std::filesystem::status(file, ignored);
  if (!std::filesystem::is_regular_file(status)) {
    in.fail("file",
            "cannot read height image " + file.string() +
                (std::filesystem::exists(status) ? ": not a regular file" : ": no such file"));
  }
  const cv::Mat image = cv::imread(file.string(), cv::IMREAD_ANYDEPTH | cv::IMREAD_GRAYSCALE);
  if (image.empty()) {
    in.fail("file", "cannot read height image " + file.string());
  }
  HeightImage height;
  image.convertTo(height.heights, CV_32FC1);
  height.mm_per_unit = in.number("mm_per_unit");
  height.offset_mm = in.number("offset_mm", 0.0);
  height.pixel_mm = in.number("pixel_mm");
  height.center_mm = in.point("center_mm", cv::Point2d(0.0, 0.0));
  return height;
}

}  // namespace horizon::sim::detail
