#include "rig.hpp"

#include <algorithm>
#include <array>
#include <string_view>

#include "object_reader.hpp"
#include "sections.hpp"

namespace horizon::config {
namespace {

constexpr std::string_view kFormat = "horizon-rig/1";
constexpr std::array<std::string_view, 7> kLogLevels{"trace", "debug",    "info", "warn",
                                                     "error", "critical", "off"};

Problem check_format(const std::string& format) {
  if (format == kFormat)
    return std::nullopt;
  return "unsupported format " + in_quotes(format) + " (this version of horizon reads " +
         std::string(kFormat) + ")";
}

// What a section read, and whether it read without a single issue: the
// cross-section checks only trust clean sections, to avoid knock-on errors.
template <class T>
struct Section {
  T value{};
  bool clean = false;
};

template <class T, class Reader>
Section<T> read_section(ObjectReader& in, std::string_view key, bool required, Reader reader) {
  const std::size_t mark = in.issues().count();
  const Json* json = required ? in.required_child(key) : in.child(key);
  Section<T> section;
  if (json != nullptr)
    section.value = reader(*json, in.path_of(key), in.issues());
  section.clean = (json != nullptr || !required) && in.issues().none_since(mark);
  return section;
}

std::vector<Lamp> in_standard_order(const std::vector<LampEntry>& entries) {
  std::vector<Lamp> lamps;
  for (const char* name : kLampNames) {
    const auto found = std::find_if(entries.begin(), entries.end(), [&](const LampEntry& entry) {
      return entry.lamp.name == name;
    });
    if (found != entries.end())
      lamps.push_back(found->lamp);
  }
  return lamps;
}

void check_across_sections(const Section<std::vector<LampEntry>>& lamps,
                           const Section<RelayConfig>& relays, const Section<CameraConfig>& camera,
                           const Section<Timing>& timing, const Section<OperatorInputConfig>& input,
                           Issues& issues) {
  check_distinct_channels(lamps.value, issues);
  if (relays.clean)
    check_channels_in_bank(lamps.value, relays.value, issues);
  if (relays.clean && input.clean)
    check_gpio_line_conflicts(relays.value, input.value, issues);
  if (camera.clean && timing.clean)
    check_lamp_on_time(camera.value, timing.value, issues);
}

}  // namespace

RigConfig read_rig(const Json& root, Issues& issues) {
  RigConfig rig;
  ObjectReader in(root, "", issues);
  std::string format;
  // Another format (a session file given by mistake, a newer rig schema) would
  // bury the one useful message under a list of meaningless ones.
  if (!in.required("format", format, check_format) && in.has("format"))
    return rig;
  in.required("name", rig.name, non_empty());
  const auto lamps = read_section<std::vector<LampEntry>>(in, "lamps", true, read_lamps);
  const auto relays = read_section<RelayConfig>(in, "relays", true, read_relays);
  const auto camera = read_section<CameraConfig>(in, "camera", true, read_camera);
  const auto timing = read_section<Timing>(in, "timing", false, read_timing);
  const auto capture = read_section<CaptureConfig>(in, "capture", false, read_capture);
  std::string state_dir = rig.state_dir.string();
  if (in.optional("state_dir", state_dir, non_empty()))
    rig.state_dir = state_dir;
  const auto api = read_section<ApiConfig>(in, "api", false, read_api);
  const auto input =
      read_section<OperatorInputConfig>(in, "operator_input", false, read_operator_input);
  in.optional("log_level", rig.log_level, one_of(kLogLevels, "log level"));
  in.reject_unknown_keys();
  check_across_sections(lamps, relays, camera, timing, input, issues);
  rig.lamps = in_standard_order(lamps.value);
  rig.relays = relays.value;
  rig.camera = camera.value;
  rig.timing = timing.value;  // an absent section reads as its defaults
  rig.capture = capture.value;
  rig.api = api.value;
  rig.operator_input = input.value;
  return rig;
}

}  // namespace horizon::config
