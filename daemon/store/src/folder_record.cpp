#include "folder_record.hpp"

#include <algorithm>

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

}  // namespace horizon::daemon::store_detail
