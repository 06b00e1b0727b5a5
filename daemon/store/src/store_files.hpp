#pragma once

// File-level building blocks of the store: durable folders, images that are
// never replaced, hard links with a copy fallback, and moving files aside.

#include <filesystem>
#include <functional>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "horizon/daemon/store/durable_writer.hpp"
#include "horizon/daemon/store/file_system_seams.hpp"
#include "horizon/pipeline/io/session.hpp"

namespace horizon::daemon::store_detail {

using Bytes = std::vector<unsigned char>;

// fsync of a folder, so that the names created or renamed in it survive a power cut.
void sync_directory(const std::filesystem::path& folder);

// Creates `folder` and any missing parents, each made durable in its parent.
void create_directories_durably(const std::filesystem::path& folder);

// Renames `from` to `to` (same file system) and makes both folders durable.
void rename_durably(const std::filesystem::path& from, const std::filesystem::path& to);

// PNG bytes with fixed settings, so the same frame always gives the same bytes
// (what makes a retried write recognisable as one).
Bytes encode_png(const cv::Mat& image);

Bytes read_file(const std::filesystem::path& file);
// "sessions/ID/session.json": a record's file as messages name it, relative
// to the state directory (a record's folder is always STATE/<kind>/<id>).
std::string manifest_label(const std::filesystem::path& folder, const std::string& file);
// A manifest's text; StoreError(Unreadable) naming `label` when it cannot be read.
std::string read_manifest_text(const std::filesystem::path& file, const std::string& label);

// Stores `png` at folder/file, creating its sub-folder, atomically.
// An image is never replaced: when `recorded` (the manifest's entry) or a file
// already on disk holds other bytes, throws StoreError(ImageExists) naming
// `what` (e.g. "target/N.png of session 2026-…"); the same bytes again are an
// idempotent retry and nothing is written.
pipeline::ImageRef put_image(const DurableWriter& disk, const std::filesystem::path& folder,
                             const std::string& file, const Bytes& png,
                             const std::optional<pipeline::ImageRef>& recorded,
                             const std::string& what);

// Gives `to` the bytes of `from` (whose sha256 must be `sha256`): a hard link
// when the file system allows one, else an atomic copy. Throws
// StoreError(Damaged) when `from` does not hold the bytes it should (a damaged
// calibration set). Returns true when it had to copy.
bool link_or_copy(const HardLinker& linker, const DurableWriter& disk,
                  const std::filesystem::path& from, const std::filesystem::path& to,
                  const std::string& sha256);

// Renames `file` to `file.orphan` (or `.orphan-2`, ... when taken) in its own
// folder; returns the new path. Nothing is ever deleted.
std::filesystem::path move_aside(const std::filesystem::path& file);

// A temporary file left by pipeline::write_file_atomically (".NAME.tmp-PID-N")
// when the process died between creating and renaming it.
bool is_leftover_temporary(const std::filesystem::path& file);

// "16x12 px", for messages.
std::string size_text(cv::Size size);

// The image in `file` decodes as an 8- or 16-bit greyscale PNG or TIFF of
// `size` (any size when `size` is empty); why not otherwise.
std::optional<std::string> image_file_problem(const std::filesystem::path& file, cv::Size size);

}  // namespace horizon::daemon::store_detail
