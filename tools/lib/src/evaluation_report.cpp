// The report of `horizon eval`: JSON with every figure, and the table it prints.

#include <iomanip>
#include <sstream>

#include "horizon/tools/evaluation.hpp"

namespace horizon::tools {
namespace {

nlohmann::json scores_json(const std::optional<ShadowScores>& scores) {
  if (!scores)
    return nullptr;
  return {{"iou", scores->iou},
          {"missed", scores->missed},
          {"false", scores->false_shadow},
          {"pixels", scores->pixels},
          {"predicted_px", scores->predicted},
          {"truth_px", scores->truth},
          {"both_px", scores->both},
          {"length_error", scores->length_error},
          {"length_runs", scores->length_runs}};
}

nlohmann::json mean_json(const std::optional<ShadowScores>& scores) {
  if (!scores)
    return nullptr;
  return {{"iou", scores->iou},
          {"missed", scores->missed},
          {"false", scores->false_shadow},
          {"length_error", scores->length_error},
          {"length_runs", scores->length_runs}};
}

nlohmann::json per_set(const std::vector<MapSetInfo>& sets,
                       const std::vector<std::optional<ShadowScores>>& scores,
                       nlohmann::json (*convert)(const std::optional<ShadowScores>&)) {
  nlohmann::json out = nlohmann::json::object();
  for (std::size_t s = 0; s < sets.size(); ++s) {
    out[sets[s].id] = convert(s < scores.size() ? scores[s] : std::nullopt);
  }
  return out;
}

nlohmann::json light_json(const LightResult& result, const std::vector<MapSetInfo>& sets) {
  const EvaluationLight& light = result.light;
  const bool positional = light.light.kind == pipeline::RelightLight::Kind::positional;
  nlohmann::json json = {{"group", light.group},
                         {"name", light.name},
                         {"kind", positional ? "positional" : "directional"},
                         {"azimuth_deg", light.light.azimuth_deg},
                         {"elevation_deg", light.light.elevation_deg},
                         {"compared_px", result.compared_px},
                         {"true_cast_px", result.true_cast_px},
                         {"scores", per_set(sets, result.scores, scores_json)}};
  const cv::Vec3d& p = positional ? light.light.position_mm : light.lamp.position_mm;
  json[positional ? "position_mm" : "truth_lamp_position_mm"] = {p[0], p[1], p[2]};
  return json;
}

nlohmann::json timings_json(const std::vector<pipeline::StageTiming>& timings) {
  nlohmann::json out = nlohmann::json::array();
  for (const pipeline::StageTiming& timing : timings) {
    out.push_back({{"stage", timing.stage}, {"seconds", timing.seconds}});
  }
  return out;
}

double total_seconds(const std::vector<pipeline::StageTiming>& timings) {
  double total = 0.0;
  for (const pipeline::StageTiming& timing : timings) {
    total += timing.seconds;
  }
  return total;
}

// Display width of UTF-8 text (the labels hold degree signs).
std::size_t display_width(const std::string& text) {
  std::size_t width = 0;
  for (const char c : text) {
    width += (static_cast<unsigned char>(c) & 0xC0U) != 0x80U ? 1 : 0;
  }
  return width;
}

std::string padded(const std::string& text, std::size_t width) {
  const std::size_t shown = display_width(text);
  return text + std::string(shown < width ? width - shown : 1, ' ');
}

std::string cell(const std::optional<ShadowScores>& scores) {
  if (!scores)
    return "n/a";
  std::ostringstream out;
  out << std::fixed << std::setprecision(2) << scores->iou << "/" << scores->missed << "/"
      << scores->false_shadow;
  return out.str();
}

// The median relative error of the shadow lengths, as a percentage, and how many runs.
std::string length_cell(const std::optional<ShadowScores>& scores) {
  if (!scores)
    return "n/a";
  if (scores->length_runs == 0)
    return "no runs";
  std::ostringstream out;
  // No spaces: a cell is one word, as in the table above.
  out << std::fixed << std::setprecision(0) << 100.0 * scores->length_error << "%("
      << scores->length_runs << ")";
  return out.str();
}

constexpr std::size_t kLabelWidth = 40;
constexpr std::size_t kCellWidth = 16;

// One table: a row per group of lights, a column per map set.
void append_table(std::ostream& out, const char* title, const Evaluation& evaluation,
                  std::string (*cell_of)(const std::optional<ShadowScores>&)) {
  out << padded(title, kLabelWidth);
  for (const MapSetInfo& set : evaluation.map_sets)
    out << padded(set.label, kCellWidth);
  out << "\n";
  for (const GroupResult& group : evaluation.groups) {
    out << padded(group.group.label, kLabelWidth);
    for (const std::optional<ShadowScores>& mean : group.means)
      out << padded(cell_of(mean), kCellWidth);
    out << "\n";
  }
}

void runtime_line(std::ostream& out, const char* title,
                  const std::vector<pipeline::StageTiming>& timings) {
  out << title;
  const char* separator = " ";
  for (const pipeline::StageTiming& timing : timings) {
    out << separator << timing.stage << " " << timing.seconds << " s";
    separator = ", ";
  }
  out << separator << "total " << total_seconds(timings) << " s\n";
}

// Without the padding after a row's last cell.
std::string trimmed_lines(const std::string& text) {
  std::string out;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos)
      end = text.size();
    std::string line = text.substr(start, end - start);
    line.erase(line.find_last_not_of(' ') + 1);
    out += line + (end < text.size() ? "\n" : "");
    start = end + 1;
  }
  return out;
}

}  // namespace

nlohmann::json to_json(const Evaluation& evaluation) {
  nlohmann::json sets = nlohmann::json::array();
  for (const MapSetInfo& set : evaluation.map_sets) {
    sets.push_back({{"id", set.id},
                    {"label", set.label},
                    {"description", set.description},
                    {"available", set.available}});
  }
  nlohmann::json lights = nlohmann::json::array();
  for (const LightResult& light : evaluation.lights) {
    lights.push_back(light_json(light, evaluation.map_sets));
  }
  nlohmann::json groups = nlohmann::json::array();
  for (const GroupResult& group : evaluation.groups) {
    groups.push_back({{"id", group.group.id},
                      {"label", group.group.label},
                      {"lights", group.lights},
                      {"means", per_set(evaluation.map_sets, group.means, mean_json)}});
  }
  const NormalErrors& n = evaluation.normals;
  return {
      {"format", kEvaluationFormat},
      {"scene", evaluation.scene},
      {"noise", evaluation.noise},
      {"seed", evaluation.seed},
      {"width", evaluation.size.width},
      {"height", evaluation.size.height},
      {"pipeline",
       {{"version", evaluation.pipeline_version}, {"parameters", evaluation.pipeline_parameters}}},
      {"metrics",
       {{"pixels", "estimated normal valid and not in true attached shadow at the light"},
        {"iou", "|P and T| / |P or T|, 1 when both are empty"},
        {"missed", "|T and not P| / |T|, 0 when T is empty"},
        {"false", "|P and not T| / |not T|"},
        {"length_error",
         "median |L_P - L_T| / L_T of cast-shadow lengths along lines away from the light, from "
         "where each true shadow starts behind an object at least 1 mm tall to where each "
         "shadow ends (runs of 3 px or more, not cut by the image or the mask)"}}},
      {"map_sets", sets},
      {"lights", lights},
      {"groups", groups},
      {"normals",
       {{"pixels_lit_by_at_least", 3},
        {"median_deg", n.median_deg},
        {"p95_deg", n.p95_deg},
        {"albedo_median_relative", n.albedo_median_relative},
        {"missing_fraction", n.missing_fraction},
        {"pixels", n.pixels}}},
      {"timings",
       {{"pipeline", timings_json(evaluation.pipeline_timings)},
        {"pipeline_total_s", total_seconds(evaluation.pipeline_timings)},
        {"evaluation", timings_json(evaluation.evaluation_timings)}}},
  };
}

std::string format_table(const Evaluation& evaluation) {
  std::ostringstream out;
  out << "scene " << evaluation.scene << ", noise " << evaluation.noise << ", seed "
      << evaluation.seed << ", " << evaluation.size.width << "x" << evaluation.size.height << "\n";
  append_table(out, "cast-shadow IoU / missed / false", evaluation, cell);
  append_table(out, "shadow length error % (runs)", evaluation, length_cell);
  for (const MapSetInfo& set : evaluation.map_sets) {
    if (!set.available) {
      out << "n/a: " << set.label << " (" << set.description << ") has no horizon maps\n";
    }
  }
  const NormalErrors& n = evaluation.normals;
  out << std::fixed << std::setprecision(2) << "normals: median " << n.median_deg << "°, p95 "
      << n.p95_deg << "° over " << n.pixels << " px lit by ≥3 lamps\n";
  runtime_line(out, "runtime:", evaluation.pipeline_timings);
  runtime_line(out, "evaluation:", evaluation.evaluation_timings);
  return trimmed_lines(out.str());
}

}  // namespace horizon::tools
