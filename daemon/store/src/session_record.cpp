// A session folder's record: pipeline's SessionManifest, with the store's own
// keys ("plan", "failure", "calibration") kept in its extra JSON.

#include "folder_record.hpp"
#include "horizon/daemon/store/store_error.hpp"
#include "horizon/pipeline/io/format_error.hpp"
#include "store_files.hpp"

namespace horizon::daemon::store_detail {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using pipeline::ImageRef;

json without_ref_keys(json details) {
  if (!details.is_object())
    return json::object();
  details.erase("file");
  details.erase("sha256");
  return details;
}

class SessionRecord final : public FolderRecord {
 public:
  SessionRecord(fs::path folder, pipeline::SessionManifest manifest)
      : folder_(std::move(folder)), manifest_(std::move(manifest)) {}

  const fs::path& folder() const override { return folder_; }
  std::string name() const override { return "session " + manifest_.id; }
  std::string state() const override { return manifest_.state; }
  void set_state(const std::string& state, const std::optional<Failure>& failure) override;
  std::optional<Failure> failure() const override;
  cv::Size frame_size() const override;
  std::vector<ImageSlot> expected_slots() const override;
  std::optional<ImageRef> recorded(const ImageSlot& slot) const override;
  void record(const ImageSlot& slot, const ImageRef& ref, const json& details) override;
  std::optional<std::uintmax_t> recorded_bytes(const ImageSlot& slot) const override;
  void save(const DurableWriter& disk) const override;
  std::unique_ptr<FolderRecord> clone() const override {
    return std::make_unique<SessionRecord>(*this);
  }

  const pipeline::SessionManifest& manifest() const { return manifest_; }
  pipeline::SessionManifest& manifest() { return manifest_; }

 private:
  json plan() const {
    const auto found = manifest_.extra.find("plan");
    return found != manifest_.extra.end() && found->is_object() ? *found : json::object();
  }
  json& image_extra(const ImageSlot& slot);

  fs::path folder_;
  pipeline::SessionManifest manifest_;
};

void SessionRecord::set_state(const std::string& state, const std::optional<Failure>& failure) {
  manifest_.state = state;
  manifest_.extra.erase("failure");
  if (failure)
    manifest_.extra["failure"] = {{"code", failure->code}, {"message", failure->message}};
}

std::optional<Failure> SessionRecord::failure() const {
  const json failure = manifest_.extra.value("failure", json());
  if (!failure.is_object())
    return std::nullopt;
  return Failure{failure.value("code", ""), failure.value("message", "")};
}

cv::Size SessionRecord::frame_size() const {
  const json frame = plan();
  return {frame.value("width", 0), frame.value("height", 0)};
}

std::vector<ImageSlot> SessionRecord::expected_slots() const {
  std::vector<ImageSlot> slots;
  for (const auto& lamp : manifest_.lamps)
    slots.push_back(ImageSlot::white(lamp.name));
  if (manifest_.geometry.checkerboard)
    slots.push_back(ImageSlot::checkerboard());
  if (plan().value("dark", false))
    slots.push_back(ImageSlot::dark());
  for (const auto& lamp : manifest_.lamps)
    slots.push_back(ImageSlot::target(lamp.name));
  return slots;
}

std::optional<ImageRef> find_ref(const std::map<std::string, ImageRef>& refs,
                                 const std::string& lamp) {
  const auto found = refs.find(lamp);
  return found == refs.end() ? std::nullopt : std::optional<ImageRef>(found->second);
}

std::optional<ImageRef> SessionRecord::recorded(const ImageSlot& slot) const {
  switch (slot.kind) {
    case ImageSlot::Kind::White:
      return find_ref(manifest_.white, slot.lamp);
    case ImageSlot::Kind::Target:
      return find_ref(manifest_.target, slot.lamp);
    case ImageSlot::Kind::Dark:
      return manifest_.dark;
    case ImageSlot::Kind::Checkerboard: {
      const auto& board = manifest_.geometry.checkerboard;
      if (!board || board->sha256.empty())
        return std::nullopt;
      return ImageRef{board->image, board->sha256};
    }
  }
  return std::nullopt;
}

json& SessionRecord::image_extra(const ImageSlot& slot) {
  switch (slot.kind) {
    case ImageSlot::Kind::White:
      return manifest_.extra["images"]["white"][slot.lamp];
    case ImageSlot::Kind::Target:
      return manifest_.extra["images"]["target"][slot.lamp];
    case ImageSlot::Kind::Dark:
      return manifest_.extra["images"]["dark"];
    case ImageSlot::Kind::Checkerboard:
      break;
  }
  return manifest_.extra["geometry"]["checkerboard"];
}

void SessionRecord::record(const ImageSlot& slot, const ImageRef& ref, const json& details) {
  switch (slot.kind) {
    case ImageSlot::Kind::White:
      manifest_.white[slot.lamp] = ref;
      break;
    case ImageSlot::Kind::Target:
      manifest_.target[slot.lamp] = ref;
      break;
    case ImageSlot::Kind::Dark:
      manifest_.dark = ref;
      break;
    case ImageSlot::Kind::Checkerboard:
      manifest_.geometry.checkerboard.value().image = ref.file;
      manifest_.geometry.checkerboard->sha256 = ref.sha256;
      break;
  }
  const json extra = without_ref_keys(details);
  if (!extra.empty())
    image_extra(slot).update(extra);
}

std::optional<std::uintmax_t> SessionRecord::recorded_bytes(const ImageSlot& slot) const {
  const json* entry = nullptr;
  const auto images = manifest_.extra.find("images");
  const auto geometry = manifest_.extra.find("geometry");
  const std::string group = slot.kind == ImageSlot::Kind::White ? "white" : "target";
  if (slot.kind == ImageSlot::Kind::Checkerboard) {
    if (geometry != manifest_.extra.end() && geometry->contains("checkerboard"))
      entry = &(*geometry)["checkerboard"];
  } else if (images != manifest_.extra.end() && images->is_object()) {
    if (slot.kind == ImageSlot::Kind::Dark && images->contains("dark"))
      entry = &(*images)["dark"];
    else if (slot.kind != ImageSlot::Kind::Dark && images->contains(group) &&
             (*images)[group].contains(slot.lamp))
      entry = &(*images)[group][slot.lamp];
  }
  if (!entry || !entry->is_object() || !entry->contains("bytes") ||
      !(*entry)["bytes"].is_number_unsigned())
    return std::nullopt;
  return (*entry)["bytes"].get<std::uintmax_t>();
}

void SessionRecord::save(const DurableWriter& disk) const {
  std::string text;
  try {
    text = pipeline::session_manifest_text(manifest_);
  } catch (const pipeline::FormatError& error) {
    throw StoreError(StoreErrorCode::InvalidManifest,
                     "session.json of " + name() + " would not be valid:\n" + error.what());
  }
  disk.write(folder_ / pipeline::kSessionManifestFile, text, "session.json of " + name());
}

}  // namespace

std::unique_ptr<FolderRecord> load_session_record(const fs::path& folder) {
  const std::string label = manifest_label(folder, pipeline::kSessionManifestFile);
  const std::string text = read_manifest_text(folder / pipeline::kSessionManifestFile, label);
  try {
    pipeline::SessionManifest manifest = pipeline::parse_session_manifest(text);
    // The store holds what the daemon captures (version 1, eight standard
    // lamps); an imported session (version 2) is not one of its sessions.
    if (manifest.format != pipeline::kSessionFormat)
      throw StoreError(StoreErrorCode::Unreadable,
                       label + " is a " + manifest.format +
                           " session (an import); the daemon's store holds only " +
                           pipeline::kSessionFormat + " sessions it captured");
    // The API finds a session by its folder's name, so the two must agree.
    if (manifest.id != folder.filename().string())
      throw StoreError(StoreErrorCode::Unreadable, label + " says its id is \"" + manifest.id +
                                                       "\", but its folder is named \"" +
                                                       folder.filename().string() +
                                                       "\": rename one to match the other");
    return std::make_unique<SessionRecord>(folder, std::move(manifest));
  } catch (const pipeline::FormatError& error) {
    throw StoreError(StoreErrorCode::Unreadable, label + " cannot be read:\n" + error.what());
  }
}

std::unique_ptr<FolderRecord> new_session_record(const fs::path& folder,
                                                 pipeline::SessionManifest manifest,
                                                 bool capture_dark, cv::Size frame_size) {
  manifest.extra["plan"] = {
      {"dark", capture_dark}, {"width", frame_size.width}, {"height", frame_size.height}};
  return std::make_unique<SessionRecord>(folder, std::move(manifest));
}

SessionInfo session_info(const FolderRecord& record) {
  const auto& manifest = dynamic_cast<const SessionRecord&>(record).manifest();
  const json calibration = manifest.extra.value("calibration", json::object());
  SessionInfo info{manifest.id,
                   manifest.created,
                   manifest.state,
                   record.failure(),
                   calibration.is_object() ? calibration.value("id", "") : "",
                   record.missing(),
                   record.folder(),
                   "",
                   ""};
  report_damage(record, info);
  return info;
}

void set_session_calibration(FolderRecord& record, const json& block) {
  dynamic_cast<SessionRecord&>(record).manifest().extra["calibration"] = block;
}

pipeline::SessionManifest session_manifest(const FolderRecord& record) {
  return dynamic_cast<const SessionRecord&>(record).manifest();
}

}  // namespace horizon::daemon::store_detail
