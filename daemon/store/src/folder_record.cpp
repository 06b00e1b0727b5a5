#include "folder_record.hpp"

#include <algorithm>

#include "horizon/daemon/store/ids.hpp"
#include "horizon/daemon/store/store_error.hpp"

namespace horizon::daemon::store_detail {

MissingImages FolderRecord::missing() const {
  MissingImages missing;
  for (const ImageSlot& slot : expected_slots()) {
    if (recorded(slot))
      continue;
    switch (slot.kind) {
      case ImageSlot::Kind::White:
        missing.white.push_back(slot.lamp);
        break;
      case ImageSlot::Kind::Target:
        missing.target.push_back(slot.lamp);
        break;
      case ImageSlot::Kind::Dark:
        missing.dark = true;
        break;
      case ImageSlot::Kind::Checkerboard:
        missing.checkerboard = true;
        break;
    }
  }
  return missing;
}

bool FolderRecord::expects(const ImageSlot& slot) const {
  const auto slots = expected_slots();
  return std::find(slots.begin(), slots.end(), slot) != slots.end();
}

std::vector<std::unique_ptr<FolderRecord>> load_readable_records(
    const std::filesystem::path& parent, const RecordLoader& load) {
  std::vector<std::unique_ptr<FolderRecord>> records;
  for (const auto& entry : std::filesystem::directory_iterator(parent)) {
    if (!valid_id(entry.path().filename().string()) || !entry.is_directory())
      continue;
    try {
      records.push_back(load(entry.path()));
    } catch (const StoreError&) {
      continue;
    }
  }
  return records;
}

}  // namespace horizon::daemon::store_detail
