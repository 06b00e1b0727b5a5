#pragma once

#include <filesystem>
#include <functional>
#include <string>

#include "horizon/daemon/store/records.hpp"

namespace horizon::daemon::store_detail {

// Hidden names in calibrations/ and sessions/: a folder being built, and one
// being deleted. Ids never start with '.', so these cannot collide with one.
inline constexpr const char* kStagingPrefix = ".new-";
inline constexpr const char* kDeletingPrefix = ".deleted-";

// Builds a new folder parent/id under the hidden name parent/.new-id, then
// renames it into place, so that a crash leaves either nothing or the whole
// folder with its manifest. On an exception the staging folder is removed.
void build_folder(const std::filesystem::path& parent, const std::string& id,
                  const std::function<void(const std::filesystem::path& staging)>& build);

// Brings a state directory back to a consistent state after a crash (see
// SessionStore::open). Must run before anything else uses the directory.
RecoveryReport recover_state_dir(const std::filesystem::path& state_dir);

}  // namespace horizon::daemon::store_detail
