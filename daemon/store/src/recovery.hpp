#pragma once

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "folder_record.hpp"
#include "horizon/daemon/store/records.hpp"

namespace horizon::daemon::store_detail {

// Hidden names in calibrations/ and sessions/: a folder being built, and one
// being deleted. Ids never start with '.', so these cannot collide with one.
inline constexpr const char* kStagingPrefix = ".new-";
inline constexpr const char* kDeletingPrefix = ".deleted-";
// A session's maps, inside its folder (made again by resume when lost).
inline constexpr const char* kMapsFolder = "maps";

// Builds a new folder parent/id under the hidden name parent/.new-id, then
// renames it into place, so that a crash leaves either nothing or the whole
// folder with its manifest. On an exception the staging folder is removed.
void build_folder(const std::filesystem::path& parent, const std::string& id,
                  const std::function<void(const std::filesystem::path& staging)>& build);

// Replaces `folder` whole (it need not exist): `build` fills the hidden
// sibling .NAME-staging, which is fsynced and swapped in (the old folder
// renamed to .NAME-replaced first, then removed). Whatever `build` throws, the
// staging folder is removed and `folder` is left as it was.
void replace_folder(const std::filesystem::path& folder,
                    const std::function<void(const std::filesystem::path& staging)>& build);

struct Recovery {
  RecoveryReport report;
  // Records recovery changed (capturing -> interrupted) but could not save,
  // for lack of space: the store holds them until a write succeeds.
  std::vector<std::unique_ptr<FolderRecord>> unsaved;
};

// Brings a state directory back to a consistent state after a crash (see
// SessionStore::open). Must run before anything else uses the directory.
Recovery recover_state_dir(const std::filesystem::path& state_dir, const DurableWriter& disk);

}  // namespace horizon::daemon::store_detail
