#pragma once

// What the store does to a session or calibration folder, written once for both.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>

#include "folder_record.hpp"
#include "horizon/daemon/store/records.hpp"
#include "store_files.hpp"

namespace horizon::daemon::store_detail {

// Throws StoreError(ImageRejected) unless `image` can be stored in `slot` of
// `record` (a planned slot, 8- or 16-bit greyscale, the record's frame size).
void check_image(const FolderRecord& record, const ImageSlot& slot, const cv::Mat& image);

// Stores already encoded PNG bytes in `slot` and records them (with their
// size) in `record`; true when the record changed and must be saved (false
// for a retry the manifest already lists). The record must be `capturing`.
bool store_image(const DurableWriter& disk, FolderRecord& record, const ImageSlot& slot,
                 const Bytes& png, const nlohmann::json& details);

// Throws StoreError(WrongState) unless the record is in `state`; `doing`
// completes the message ("store an image in").
void require_state(const FolderRecord& record, const std::string& state, const std::string& doing);

// Moves the record to `complete` (not saved) after checking that nothing is missing.
void complete(FolderRecord& record);

// The details the store keeps beside an image it recorded: `details` and its size.
nlohmann::json with_size(nlohmann::json details, std::uintmax_t bytes);

// Files in planned slots that are on disk but not in the manifest (a crash
// fell between an image's rename and the manifest's update): recorded when
// they are readable images of the record's size, else renamed to .orphan.
// `label` prefixes the paths in the report ("sessions/ID"). Returns true when
// the record changed (the caller saves it).
bool adopt_unrecorded_images(FolderRecord& record, const std::string& label,
                             RecoveryReport& report);

// Removes what atomic writes left behind anywhere under `folder`.
void remove_leftover_temporaries(const std::filesystem::path& folder, const std::string& label,
                                 RecoveryReport& report);

}  // namespace horizon::daemon::store_detail
