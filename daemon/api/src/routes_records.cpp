// The store's records as the API shows them (docs/api.md).

#include <chrono>

#include "routes_internal.hpp"

namespace horizon::daemon::api::detail {

using nlohmann::json;

namespace {

std::chrono::seconds warn_age(const config::RigConfig& rig) {
  return std::chrono::seconds(static_cast<long long>(rig.capture.calibration_warn_age_h * 3600.0));
}

json image_refs_json(const std::map<std::string, pipeline::ImageRef>& refs) {
  json out = json::object();
  for (const auto& [lamp, ref] : refs) {
    out[lamp] = {{"file", ref.file}, {"sha256", ref.sha256}};
  }
  return out;
}

json text_or_null(const std::string& text) {
  return text.empty() ? json(nullptr) : json(text);
}

}  // namespace

json failure_json(const std::optional<Failure>& failure) {
  if (!failure) {
    return nullptr;
  }
  return {{"code", failure->code}, {"message", failure->message}};
}

json missing_json(const MissingImages& missing) {
  return {{"white", missing.white},
          {"target", missing.target},
          {"dark", missing.dark},
          {"checkerboard", missing.checkerboard},
          {"description", missing.empty() ? "" : missing.description()}};
}

json session_json(const SessionInfo& info) {
  if (info.state == kUnreadable) {
    // Only what the folder's name says: nothing of session.json can be trusted.
    return {{"id", info.id},
            {"created", nullptr},
            {"state", info.state},
            {"problem", info.problem},
            {"recorded_state", nullptr},
            {"failure", nullptr},
            {"calibration_id", nullptr},
            {"missing", nullptr}};
  }
  return {{"id", info.id},
          {"created", info.created},
          {"state", info.state},
          {"problem", text_or_null(info.problem)},
          {"recorded_state", text_or_null(info.recorded_state)},
          {"failure", failure_json(info.failure)},
          {"calibration_id", info.calibration_id},
          {"missing", missing_json(info.missing)}};
}

json calibration_json(const CalibrationInfo& info, const config::RigConfig& rig) {
  if (info.state == kUnreadable) {
    return {{"id", info.id},           {"created", nullptr}, {"state", info.state},
            {"problem", info.problem}, {"failure", nullptr}, {"current", info.current}};
  }
  const std::chrono::seconds age = info.age(std::chrono::system_clock::now());
  json out = {{"id", info.id},
              {"created", info.created},
              {"state", info.state},
              {"problem", text_or_null(info.problem)},
              {"recorded_state", text_or_null(info.recorded_state)},
              {"failure", failure_json(info.failure)},
              {"current", info.current},
              {"frame_size", {info.frame_size.width, info.frame_size.height}},
              {"lamps", info.lamps},
              {"white", image_refs_json(info.white)},
              {"missing", missing_json(info.missing)},
              {"checks", info.checks},
              {"details", info.details},
              {"age_s", age.count()},
              {"past_warn_age", age > warn_age(rig)}};
  out["dark"] =
      info.dark ? json{{"file", info.dark->file}, {"sha256", info.dark->sha256}} : json(nullptr);
  out["checkerboard"] = info.checkerboard ? json{{"file", info.checkerboard->file},
                                                 {"sha256", info.checkerboard->sha256}}
                                          : json(nullptr);
  return out;
}

json current_calibration_json(const SessionStore& store, const config::RigConfig& rig) {
  const std::optional<CalibrationInfo> current = store.current_calibration();
  if (!current) {
    return nullptr;
  }
  if (current->state == kUnreadable || current->state == kDamaged) {
    // Not "no calibration yet": the set is there, and says what is wrong with it.
    return {{"id", current->id},
            {"state", current->state},
            {"age_s", nullptr},
            {"problem", current->problem},
            {"warning", "calibration " + current->id + " is " + current->state + ": " +
                            current->problem + "; run a new calibration (horizon calibrate)"}};
  }
  const std::chrono::seconds age = current->age(std::chrono::system_clock::now());
  json warning = nullptr;
  if (age > warn_age(rig)) {
    warning = "calibration " + current->id + " is " + std::to_string(age.count() / 3600) +
              " h old (more than capture.calibration_warn_age_h = " +
              std::to_string(static_cast<long long>(rig.capture.calibration_warn_age_h)) +
              " h): run a new calibration";
  }
  return {{"id", current->id},
          {"state", current->state},
          {"age_s", age.count()},
          {"problem", nullptr},
          {"warning", warning}};
}

}  // namespace horizon::daemon::api::detail
