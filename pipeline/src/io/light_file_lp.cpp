// relight's .lp light files: a count, then `filename x y z` per light.

#include <algorithm>
#include <charconv>
#include <cmath>
#include <map>
#include <sstream>

#include "horizon/pipeline/io/light_file.hpp"
#include "light_checks.hpp"

namespace horizon::pipeline {
namespace {

struct Line {
  int number;  // 1-based, counting every physical line
  std::string text;
};

// Splits on '\n' and drops a trailing '\r' (files written on Windows) and a
// leading UTF-8 byte order mark; blank lines are skipped but still counted.
std::vector<Line> content_lines(const std::string& text) {
  std::vector<Line> lines;
  std::istringstream in(text);
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (number == 1 && line.starts_with("\xEF\xBB\xBF"))
      line.erase(0, 3);
    if (!line.empty() && line.back() == '\r')
      line.pop_back();
    if (line.find_first_not_of(" \t") != std::string::npos)
      lines.push_back({number, line});
  }
  return lines;
}

// A number in C notation, or with a comma as decimal separator (files
// written where that is the locale's). Never depends on the process locale.
std::optional<double> parse_number(std::string token) {
  std::replace(token.begin(), token.end(), ',', '.');
  if (!token.empty() && token.front() == '+')
    token.erase(0, 1);
  double value = 0.0;
  const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (error != std::errc() || end != token.data() + token.size() || !std::isfinite(value))
    return std::nullopt;
  return value;
}

int parse_count(const Line& line, const std::string& where) {
  std::string token = line.text;
  token.erase(0, token.find_first_not_of(" \t"));
  token.erase(token.find_last_not_of(" \t") + 1);
  int count = 0;
  const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), count);
  if (error != std::errc() || end != token.data() + token.size() || count <= 0)
    throw ImportError(where +
                      ": expected the number of lights (a positive integer) on the first "
                      "line, got \"" +
                      token + "\"");
  return count;
}

// The whitespace-separated fields of a line with where each starts, so the
// file name can be cut out with its own spacing.
struct Field {
  std::size_t start;
  std::string text;
};

std::vector<Field> fields_of(const std::string& line) {
  std::vector<Field> fields;
  std::size_t at = 0;
  while ((at = line.find_first_not_of(" \t", at)) != std::string::npos) {
    const std::size_t end = std::min(line.find_first_of(" \t", at), line.size());
    fields.push_back({at, line.substr(at, end - at)});
    at = end;
  }
  return fields;
}

// The last three fields are the direction; everything before them, spaces
// included, is the file name.
LightEntry parse_light(const Line& line, const std::string& where) {
  const auto fields = fields_of(line.text);
  if (fields.size() < 4)
    throw ImportError(where + ": expected \"filename x y z\", got \"" + line.text + "\"");
  const std::size_t first = fields.size() - 3;
  cv::Vec3d direction;
  for (int k = 0; k < 3; ++k) {
    const auto value = parse_number(fields[first + k].text);
    if (!value)
      throw ImportError(where + ": \"" + fields[first + k].text + "\" is not a number (the " +
                        "xyz"[k] + " of the direction)");
    direction[k] = *value;
  }
  std::string name =
      line.text.substr(fields.front().start, fields[first].start - fields.front().start);
  name.erase(name.find_last_not_of(" \t") + 1);
  return {name, io_detail::checked_direction(direction, where), where};
}

}  // namespace

LightFile parse_lp(const std::string& text, const std::string& label) {
  const auto lines = content_lines(text);
  if (lines.empty())
    throw ImportError(label + ": the file is empty (expected the number of lights on line 1)");
  const int count = parse_count(lines.front(), label + ":" + std::to_string(lines[0].number));
  const int listed = static_cast<int>(lines.size()) - 1;
  if (listed < count)
    throw ImportError(label + ":" + std::to_string(lines[0].number) + ": the file announces " +
                      std::to_string(count) + " lights but lists " + std::to_string(listed));
  if (listed > count)
    throw ImportError(label + ":" + std::to_string(lines[count + 1].number) +
                      ": more lights than the " + std::to_string(count) +
                      " the first line announces");
  LightFile file;
  file.format = "lp";
  std::map<std::string, std::string> first_seen;
  for (int i = 1; i <= count; ++i) {
    const std::string where = label + ":" + std::to_string(lines[i].number);
    LightEntry entry = parse_light(lines[i], where);
    const auto [seen, inserted] = first_seen.emplace(entry.image, where);
    if (!inserted)
      throw ImportError(where + ": image \"" + entry.image + "\" is listed twice (first at " +
                        seen->second + ")");
    file.lights.push_back(entry);
  }
  return file;
}

}  // namespace horizon::pipeline
