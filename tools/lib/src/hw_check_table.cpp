// hw-check's printed report: devices, the dark frame, one row per lamp, advice.

#include <cstdio>
#include <sstream>

#include "horizon/tools/hw_check.hpp"

namespace horizon::tools {

namespace {

std::string padded(const std::string& text, std::size_t width, bool right) {
  if (text.size() >= width) {
    return text;
  }
  const std::string fill(width - text.size(), ' ');
  return right ? fill + text : text + fill;
}

std::string percent(double fraction, int decimals) {
  char text[32];
  std::snprintf(text, sizeof text, "%.*f %%", decimals, fraction * 100.0);
  return text;
}

std::string row(const LampCheck& lamp) {
  return padded(lamp.lamp, 6, false) + padded(std::to_string(lamp.channel), 7, true) +
         padded(percent(lamp.over_dark, 1), 11, true) +
         padded(percent(lamp.frame.bright_end, 1), 12, true) +
         padded(percent(lamp.frame.saturated_fraction, 2), 11, true) + "  " + verdict_text(lamp);
}

}  // namespace

std::string format_hw_check(const HwCheckReport& report) {
  std::ostringstream out;
  out << "devices:\n";
  for (const std::string& device : report.devices) {
    out << "  " << device << "\n";
  }
  char exposure[96];
  std::snprintf(exposure, sizeof exposure, "exposure %.0f µs, gain %.2f", report.exposure_us,
                report.gain);
  out << exposure << "; figures are linear, in % of full scale\n";
  out << "dark frame (all lamps off): mean " << percent(report.dark.mean, 2) << ", bright end "
      << percent(report.dark.bright_end, 1) << "\n\n";
  out << "lamp  channel  over dark  bright end  saturated  verdict\n";
  for (const LampCheck& lamp : report.lamps) {
    out << row(lamp) << "\n";
  }
  if (!report.notes.empty()) {
    out << "\n";
    for (const std::string& note : report.notes) {
      out << note << "\n";
    }
  }
  return out.str();
}

}  // namespace horizon::tools
