#include "horizon/daemon/store/durable_writer.hpp"

#include <cerrno>

#include "horizon/daemon/store/disk_space.hpp"
#include "horizon/daemon/store/store_error.hpp"

namespace horizon::daemon {
namespace {

namespace fs = std::filesystem;

bool is_disk_full(const std::error_code& code) {
  return code.category() == std::generic_category() &&
         (code.value() == ENOSPC || code.value() == EDQUOT);
}

}  // namespace

DurableWriter::DurableWriter(std::shared_ptr<const FileWriter> writer,
                             std::shared_ptr<const FreeSpaceProbe> free_space, fs::path state_dir)
    : writer_(std::move(writer)),
      free_space_(std::move(free_space)),
      state_dir_(std::move(state_dir)) {}

void DurableWriter::write(const fs::path& file, std::span<const unsigned char> bytes,
                          const std::string& what) const {
  run(what, bytes.size(), [&] { writer_->write_atomically(file, bytes); });
}

void DurableWriter::write(const fs::path& file, std::string_view text,
                          const std::string& what) const {
  const auto* data = reinterpret_cast<const unsigned char*>(text.data());
  write(file, std::span<const unsigned char>(data, text.size()), what);
}

void DurableWriter::run(const std::string& what, std::uintmax_t bytes,
                        const std::function<void()>& step) const {
  try {
    step();
  } catch (const std::system_error& error) {
    fail(what, bytes, error, std::chrono::steady_clock::now());
  }
}

void DurableWriter::fail(const std::string& what, std::uintmax_t bytes,
                         const std::system_error& error,
                         std::chrono::steady_clock::time_point refused) const {
  const std::string sized = bytes > 0 ? what + " (" + bytes_text(bytes, Rounding::Up) + ")" : what;
  // The errno's text only: error.what() names the file by its absolute path.
  if (!is_disk_full(error.code())) {
    throw StoreError(StoreErrorCode::Io, "cannot store " + sized + ": " + error.code().message(),
                     refused);
  }
  std::string free_text;
  try {
    free_text =
        " (" + bytes_text(free_space_->available_bytes(state_dir_), Rounding::Down) + " free)";
  } catch (const std::exception&) {  // NOLINT(bugprone-empty-catch): the sizes are a courtesy
  }
  throw StoreError(StoreErrorCode::DiskFull,
                   "cannot store " + sized + ": the disk is full" + free_text, refused);
}

}  // namespace horizon::daemon
