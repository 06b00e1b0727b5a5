// A calibration set's record: calibration.json (format "horizon-calibration/1"),
// kept as a JSON document so every key it holds survives a rewrite.
//
// {"format": "horizon-calibration/1", "id": "...", "created": "...Z",
//  "state": "capturing|interrupted|complete|failed", "failure": {"code", "message"},
//  "plan": {"lamps": ["N", ...], "dark": true, "checkerboard": true, "width": W, "height": H},
//  "images": {"white": {"N": {"file": "white/N.png", "sha256": "..."}},
//             "dark": {...}, "checkerboard": {...}},
//  "checks": {...}, "details": {...}}

#include <set>

#include "folder_record.hpp"
#include "horizon/daemon/store/ids.hpp"
#include "horizon/daemon/store/store_error.hpp"
#include "horizon/json/bounded_parse.hpp"
#include "horizon/pipeline/io/directions.hpp"
#include "horizon/pipeline/io/sha256.hpp"
#include "store_files.hpp"

namespace horizon::daemon::store_detail {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using pipeline::ImageRef;

const std::set<std::string> kStates{kCapturing, kInterrupted, kComplete, kFailed};

// Collects what is wrong with a calibration.json, so one message lists it all.
class Problems {
 public:
  void add(const std::string& problem) { problems_.push_back(problem); }
  bool empty() const { return problems_.empty(); }
  void throw_if_any(const std::string& label) const {
    if (problems_.empty())
      return;
    std::string text = label + " cannot be read:";
    for (const auto& problem : problems_)
      text += "\n" + problem;
    throw StoreError(StoreErrorCode::Unreadable, text);
  }

 private:
  std::vector<std::string> problems_;
};

void check_ref(const json& entry, const ImageSlot& slot, Problems& problems) {
  const std::string where = "images entry for " + slot.description();
  if (!entry.is_object() || !entry.contains("file") || !entry.contains("sha256")) {
    problems.add(where + ": expected {\"file\", \"sha256\"}");
    return;
  }
  // Only the fixed names are accepted, so no entry can point outside the folder.
  if (entry["file"] != slot.file())
    problems.add(where + ": \"file\" must be \"" + slot.file() + "\"");
  if (!entry["sha256"].is_string() || !pipeline::is_sha256_hex(entry["sha256"].get<std::string>()))
    problems.add(where + ": \"sha256\" must be 64 lower-case hex digits");
}

void check_plan(const json& plan, Problems& problems) {
  if (!plan.is_object()) {
    problems.add("\"plan\" must be an object");
    return;
  }
  const json lamps = plan.value("lamps", json());
  if (!lamps.is_array())
    problems.add("plan.lamps must be an array of lamp names");
  for (const auto& lamp : lamps.is_array() ? lamps : json::array()) {
    if (!lamp.is_string() || !pipeline::standard_azimuth_deg(lamp.get<std::string>()))
      problems.add("plan.lamps: " + lamp.dump() + " is not a lamp name");
  }
  for (const char* key : {"dark", "checkerboard"}) {
    if (!plan.value(key, json()).is_boolean())
      problems.add(std::string("plan.") + key + " must be true or false");
  }
  for (const char* key : {"width", "height"}) {
    if (!plan.value(key, json()).is_number_integer())
      problems.add(std::string("plan.") + key + " must be an integer");
  }
}

void check_images(const json& images, Problems& problems) {
  const json white = images.value("white", json::object());
  if (!white.is_object()) {
    problems.add("images.white must be an object");
    return;
  }
  for (const auto& [lamp, entry] : white.items()) {
    if (pipeline::standard_azimuth_deg(lamp))
      check_ref(entry, ImageSlot::white(lamp), problems);
    else
      problems.add("images.white: \"" + lamp + "\" is not a lamp name");
  }
  if (images.contains("dark"))
    check_ref(images["dark"], ImageSlot::dark(), problems);
  if (images.contains("checkerboard"))
    check_ref(images["checkerboard"], ImageSlot::checkerboard(), problems);
}

void check_document(const json& document, Problems& problems) {
  if (!document.is_object()) {
    problems.add("expected a JSON object");
    return;
  }
  if (document.value("format", json()) != kCalibrationFormat) {
    problems.add(std::string("\"format\" must be \"") + kCalibrationFormat + "\"");
    return;
  }
  if (!document.value("id", json()).is_string() || !valid_id(document["id"].get<std::string>()))
    problems.add("\"id\" must be a valid id");
  const json created = document.value("created", json());
  if (!created.is_string() || !parse_iso_utc(created.get<std::string>()))
    problems.add("\"created\" must be an ISO 8601 UTC time");
  const json state = document.value("state", json());
  if (!state.is_string() || !kStates.contains(state.get<std::string>()))
    problems.add("\"state\" must be capturing, interrupted, complete or failed");
  check_plan(document.value("plan", json()), problems);
  const json images = document.value("images", json());
  if (images.is_object())
    check_images(images, problems);
  else
    problems.add("\"images\" must be an object");
}

class CalibrationRecord final : public FolderRecord {
 public:
  CalibrationRecord(fs::path folder, json document)
      : folder_(std::move(folder)), document_(std::move(document)) {}

  const fs::path& folder() const override { return folder_; }
  std::string name() const override { return "calibration " + id(); }
  std::string state() const override { return document_["state"]; }
  void set_state(const std::string& state, const std::optional<Failure>& failure) override;
  std::optional<Failure> failure() const override;
  cv::Size frame_size() const override {
    return {document_["plan"]["width"].get<int>(), document_["plan"]["height"].get<int>()};
  }
  std::vector<ImageSlot> expected_slots() const override;
  std::optional<ImageRef> recorded(const ImageSlot& slot) const override;
  void record(const ImageSlot& slot, const ImageRef& ref, const json& details) override;
  std::optional<std::uintmax_t> recorded_bytes(const ImageSlot& slot) const override;
  void save(const DurableWriter& disk) const override;
  std::unique_ptr<FolderRecord> clone() const override {
    return std::make_unique<CalibrationRecord>(*this);
  }

  std::string id() const { return document_["id"]; }
  const json& document() const { return document_; }
  json& document() { return document_; }

 private:
  const json* entry(const ImageSlot& slot) const;

  fs::path folder_;
  json document_;
};

void CalibrationRecord::set_state(const std::string& state, const std::optional<Failure>& failure) {
  document_["state"] = state;
  document_.erase("failure");
  if (failure)
    document_["failure"] = {{"code", failure->code}, {"message", failure->message}};
}

std::optional<Failure> CalibrationRecord::failure() const {
  const json failure = document_.value("failure", json());
  if (!failure.is_object())
    return std::nullopt;
  return Failure{failure.value("code", ""), failure.value("message", "")};
}

std::vector<ImageSlot> CalibrationRecord::expected_slots() const {
  std::vector<ImageSlot> slots;
  for (const auto& lamp : document_["plan"]["lamps"])
    slots.push_back(ImageSlot::white(lamp.get<std::string>()));
  if (document_["plan"]["dark"].get<bool>())
    slots.push_back(ImageSlot::dark());
  if (document_["plan"]["checkerboard"].get<bool>())
    slots.push_back(ImageSlot::checkerboard());
  return slots;
}

const json* CalibrationRecord::entry(const ImageSlot& slot) const {
  const json& images = document_["images"];
  if (slot.kind == ImageSlot::Kind::Target)
    return nullptr;
  if (slot.kind == ImageSlot::Kind::White) {
    const auto white = images.find("white");
    if (white == images.end())
      return nullptr;
    const auto found = white->find(slot.lamp);
    return found == white->end() ? nullptr : &*found;
  }
  const auto found = images.find(slot.kind == ImageSlot::Kind::Dark ? "dark" : "checkerboard");
  return found == images.end() ? nullptr : &*found;
}

std::optional<ImageRef> CalibrationRecord::recorded(const ImageSlot& slot) const {
  const json* found = entry(slot);
  if (!found)
    return std::nullopt;
  return ImageRef{(*found)["file"], (*found)["sha256"]};
}

void CalibrationRecord::record(const ImageSlot& slot, const ImageRef& ref, const json& details) {
  json value = details.is_object() ? details : json::object();
  value["file"] = ref.file;
  value["sha256"] = ref.sha256;
  json& images = document_["images"];
  if (slot.kind == ImageSlot::Kind::White)
    images["white"][slot.lamp] = value;
  else if (slot.kind == ImageSlot::Kind::Dark)
    images["dark"] = value;
  else if (slot.kind == ImageSlot::Kind::Checkerboard)
    images["checkerboard"] = value;
  else
    throw StoreError(StoreErrorCode::ImageRejected, "a calibration set holds no target images");
}

std::optional<std::uintmax_t> CalibrationRecord::recorded_bytes(const ImageSlot& slot) const {
  const json* found = entry(slot);
  if (!found || !found->contains("bytes") || !(*found)["bytes"].is_number_unsigned())
    return std::nullopt;
  return (*found)["bytes"].get<std::uintmax_t>();
}

void CalibrationRecord::save(const DurableWriter& disk) const {
  disk.write(folder_ / kCalibrationManifestFile, document_.dump(2) + "\n",
             std::string(kCalibrationManifestFile) + " of " + name());
}

}  // namespace

std::unique_ptr<FolderRecord> load_calibration_record(const fs::path& folder) {
  const std::string label = manifest_label(folder, kCalibrationManifestFile);
  bounded_json::Parsed<json> parsed =
      bounded_json::try_parse(read_manifest_text(folder / kCalibrationManifestFile, label));
  json document = parsed.value ? std::move(*parsed.value) : json();
  Problems problems;
  if (!parsed.value)
    problems.add(parsed.failure.message());
  else
    check_document(document, problems);
  if (problems.empty() && document["id"] != folder.filename().string())
    problems.add("its id is " + document["id"].dump() + ", but its folder is named \"" +
                 folder.filename().string() + "\": rename one to match the other");
  problems.throw_if_any(label);
  return std::make_unique<CalibrationRecord>(folder, std::move(document));
}

std::unique_ptr<FolderRecord> new_calibration_record(const fs::path& folder, const std::string& id,
                                                     const std::string& created,
                                                     const NewCalibration& plan) {
  json document{{"format", kCalibrationFormat},
                {"id", id},
                {"created", created},
                {"state", kCapturing},
                {"plan",
                 {{"lamps", plan.lamps},
                  {"dark", plan.dark},
                  {"checkerboard", plan.checkerboard},
                  {"width", plan.frame_size.width},
                  {"height", plan.frame_size.height}}},
                {"images", {{"white", json::object()}}},
                {"checks", json::object()},
                {"details", plan.details}};
  Problems problems;
  check_document(document, problems);
  problems.throw_if_any(manifest_label(folder, kCalibrationManifestFile));
  return std::make_unique<CalibrationRecord>(folder, std::move(document));
}

CalibrationInfo calibration_info(const FolderRecord& record) {
  const auto& calibration = dynamic_cast<const CalibrationRecord&>(record);
  const json& document = calibration.document();
  CalibrationInfo info;
  info.id = calibration.id();
  info.created = document["created"];
  info.created_time = parse_iso_utc(info.created).value();
  info.state = record.state();
  info.failure = record.failure();
  info.frame_size = record.frame_size();
  info.lamps = document["plan"]["lamps"].get<std::vector<std::string>>();
  for (const auto& lamp : info.lamps) {
    if (auto ref = record.recorded(ImageSlot::white(lamp)))
      info.white[lamp] = *ref;
  }
  info.dark = record.recorded(ImageSlot::dark());
  info.checkerboard = record.recorded(ImageSlot::checkerboard());
  info.checks = document.value("checks", json::object());
  info.details = document.value("details", json::object());
  info.missing = record.missing();
  info.folder = record.folder();
  report_damage(record, info);
  return info;
}

void set_calibration_checks(FolderRecord& record, const json& checks) {
  dynamic_cast<CalibrationRecord&>(record).document()["checks"] = checks;
}

}  // namespace horizon::daemon::store_detail
