// hw-check's measurements and verdicts: each lamp against the dark frame and
// against the brightest lamp, never against numbers tuned to one scene.

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "horizon/pipeline/linearise.hpp"
#include "horizon/tools/hw_check.hpp"

namespace horizon::tools {

namespace {

constexpr int kCodes = 65536;
// A dark frame whose bright end passes this (10 % of full scale) shows stray light.
constexpr double kBrightDark = 0.1;

pipeline::SessionCamera session_camera_of(const config::CameraConfig& camera) {
  pipeline::SessionCamera out;
  switch (camera.response.kind) {
    case config::ResponseKind::Srgb:
      out.response.kind = pipeline::Response::Srgb;
      break;
    case config::ResponseKind::Gamma:
      out.response.kind = pipeline::Response::Gamma;
      break;
    case config::ResponseKind::Linear:
      out.response.kind = pipeline::Response::Linear;
      break;
  }
  out.response.gamma = camera.response.gamma;
  out.black_level = camera.black_level;
  return out;
}

std::vector<std::uint64_t> histogram_of(const cv::Mat& frame) {
  if (frame.type() != CV_16UC1) {
    throw std::invalid_argument("hw-check expects CV_16UC1 frames");
  }
  std::vector<std::uint64_t> counts(kCodes, 0);
  for (int row = 0; row < frame.rows; ++row) {
    const auto* pixel = frame.ptr<std::uint16_t>(row);
    for (int col = 0; col < frame.cols; ++col) {
      ++counts[pixel[col]];
    }
  }
  return counts;
}

double two_significant_figures(double value) {
  if (value <= 0.0) {
    return value;
  }
  const double unit = std::pow(10.0, std::floor(std::log10(value)) - 1.0);
  return std::round(value / unit) * unit;
}

std::string percent(double fraction, int decimals = 1) {
  char text[32];
  std::snprintf(text, sizeof text, "%.*f %%", decimals, fraction * 100.0);
  return text;
}

std::string microseconds(double us) {
  return std::to_string(static_cast<long long>(std::llround(us))) + " µs";
}

LampVerdict verdict_of(const LampCheck& lamp, double dead_limit,
                       const HwCheckThresholds& thresholds) {
  if (lamp.over_dark < dead_limit) {
    return LampVerdict::DeadLamp;
  }
  if (lamp.frame.saturated_fraction > thresholds.max_saturated_fraction) {
    return LampVerdict::Saturated;
  }
  if (lamp.frame.bright_end < thresholds.min_bright_end) {
    return LampVerdict::TooDark;
  }
  return LampVerdict::Ok;
}

std::vector<std::string> lamps_with(const HwCheckReport& report, LampVerdict verdict) {
  std::vector<std::string> names;
  for (const LampCheck& lamp : report.lamps) {
    if (lamp.verdict == verdict) {
      names.push_back(lamp.lamp + " (channel " + std::to_string(lamp.channel) + ")");
    }
  }
  return names;
}

std::string joined(const std::vector<std::string>& items) {
  std::string text;
  for (const std::string& item : items) {
    text += (text.empty() ? "" : ", ") + item;
  }
  return text;
}

void note_exposure(HwCheckReport& report, const config::RigConfig& config) {
  std::optional<double> lowest;
  for (const LampCheck& lamp : report.lamps) {
    if (lamp.suggested_exposure_us) {
      lowest = std::min(lowest.value_or(*lamp.suggested_exposure_us), *lamp.suggested_exposure_us);
    }
  }
  if (!lowest) {
    return;
  }
  report.notes.push_back("too dark: set camera.exposure_us to " + microseconds(*lowest) +
                         " (the lowest suggestion, so the brightest lamp does not clip) and run "
                         "hw-check again");
  const int frames = std::max(1, config.camera.frames_to_average) + 1;
  const double lamp_on_ms = config.timing.lamp_settle_ms + frames * *lowest / 1000.0;
  if (lamp_on_ms >= config.timing.max_lamp_on_ms) {
    report.notes.push_back(
        "at that exposure a capture keeps a lamp on longer than "
        "timing.max_lamp_on_ms: raise camera.gain instead, or brighten the "
        "lamps");
  }
}

void add_notes(HwCheckReport& report, const config::RigConfig& config, double brightest,
               const HwCheckThresholds& thresholds) {
  if (brightest < thresholds.min_light_over_dark) {
    report.notes.push_back(
        "no lamp lit the scene measurably: check the lamps' mains supply and fuses and the relay "
        "wiring; if the lamps do light, the exposure (" +
        microseconds(report.exposure_us) + ") is far too short");
  } else if (const auto dead = lamps_with(report, LampVerdict::DeadLamp); !dead.empty()) {
    report.notes.push_back("dead lamp " + joined(dead) +
                           ": check its bulb, its fuse, its aim and the wiring of its relay "
                           "channel");
  }
  if (const auto saturated = lamps_with(report, LampVerdict::Saturated); !saturated.empty()) {
    report.notes.push_back("saturated under " + joined(saturated) +
                           ": shorten camera.exposure_us or lower camera.gain");
  }
  note_exposure(report, config);
  if (report.dark.bright_end > kBrightDark) {
    report.notes.push_back("the dark frame is bright (" + percent(report.dark.bright_end) +
                           " of full scale with every lamp off): stray light reaches the "
                           "target; darken the room or shield the bench");
  }
}

}  // namespace

FrameStats frame_stats(const cv::Mat& frame, const config::CameraConfig& camera,
                       const HwCheckThresholds& thresholds) {
  const std::vector<std::uint64_t> counts = histogram_of(frame);
  const std::vector<float> linear = pipeline::linearisation_lut(CV_16U, session_camera_of(camera));
  const int clipped_from = pipeline::saturation_code(CV_16U, pipeline::LinearisationParams{});
  const auto pixels = static_cast<double>(frame.total());
  FrameStats stats;
  if (pixels == 0.0) {
    return stats;
  }
  double sum = 0.0;
  std::uint64_t clipped = 0;
  std::uint64_t seen = 0;
  bool bright_end_found = false;
  const double bright_end_rank = thresholds.bright_end_percentile * pixels;
  for (int code = 0; code < kCodes; ++code) {
    const std::uint64_t count = counts[static_cast<std::size_t>(code)];
    const double value = linear[static_cast<std::size_t>(code)];
    sum += value * static_cast<double>(count);
    clipped += code >= clipped_from ? count : 0;
    seen += count;
    if (!bright_end_found && count > 0 && static_cast<double>(seen) >= bright_end_rank) {
      stats.bright_end = value;
      bright_end_found = true;
    }
  }
  stats.mean = sum / pixels;
  stats.saturated_fraction = static_cast<double>(clipped) / pixels;
  return stats;
}

void judge_lamps(HwCheckReport& report, const config::RigConfig& config,
                 const HwCheckThresholds& thresholds) {
  double brightest = 0.0;
  for (LampCheck& lamp : report.lamps) {
    lamp.over_dark = lamp.frame.mean - report.dark.mean;
    brightest = std::max(brightest, lamp.over_dark);
  }
  const double dead_limit =
      std::max(thresholds.min_light_over_dark, thresholds.dead_fraction_of_brightest * brightest);
  for (LampCheck& lamp : report.lamps) {
    lamp.verdict = verdict_of(lamp, dead_limit, thresholds);
    lamp.suggested_exposure_us.reset();
    if (lamp.verdict == LampVerdict::TooDark && lamp.frame.bright_end > 0.0) {
      // Linear values scale with the exposure, the lamp's light and stray light alike.
      lamp.suggested_exposure_us = two_significant_figures(
          report.exposure_us * thresholds.target_bright_end / lamp.frame.bright_end);
    }
  }
  report.notes.clear();
  add_notes(report, config, brightest, thresholds);
}

std::string verdict_text(const LampCheck& lamp) {
  switch (lamp.verdict) {
    case LampVerdict::Ok:
      return "ok";
    case LampVerdict::DeadLamp:
      return "dead lamp";
    case LampVerdict::Saturated:
      return "saturated";
    case LampVerdict::TooDark:
      return lamp.suggested_exposure_us
                 ? "too dark (try exposure " + microseconds(*lamp.suggested_exposure_us) + ")"
                 : "too dark";
  }
  return "unknown";
}

}  // namespace horizon::tools
