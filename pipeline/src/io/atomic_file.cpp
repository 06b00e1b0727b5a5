#include "horizon/pipeline/io/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <string>
#include <system_error>

namespace horizon::pipeline {
namespace {

[[noreturn]] void fail(const std::string& what, const std::filesystem::path& file) {
  throw std::system_error(errno, std::generic_category(), what + " " + file.string());
}

// A name no other writer (thread or process) uses at the same time; hidden so
// a directory listing of a half-finished write does not look like data.
std::filesystem::path temporary_name(const std::filesystem::path& file) {
  static std::atomic<unsigned> counter{0};
  const std::string name = "." + file.filename().string() + ".tmp-" + std::to_string(getpid()) +
                           "-" + std::to_string(counter++);
  return file.parent_path() / name;
}

void write_all(int fd, std::span<const unsigned char> bytes, const std::filesystem::path& file) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t written = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (written < 0 && errno == EINTR)
      continue;
    if (written < 0)
      fail("cannot write", file);
    done += static_cast<std::size_t>(written);
  }
}

// Writes and fsyncs the temporary file; it must be durable before the rename
// makes it visible under the real name.
void write_temporary(const std::filesystem::path& temporary, std::span<const unsigned char> bytes,
                     const std::filesystem::path& file) {
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0)
    fail("cannot create a temporary file to write", file);
  try {
    write_all(fd, bytes, file);
    if (::fsync(fd) != 0)
      fail("cannot fsync", file);
  } catch (...) {
    ::close(fd);
    throw;
  }
  if (::close(fd) != 0)
    fail("cannot close", file);
}

// Makes the rename itself durable.
void sync_folder(const std::filesystem::path& folder, const std::filesystem::path& file) {
  const int fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0)
    fail("cannot open the folder to fsync after writing", file);
  const int status = ::fsync(fd);
  ::close(fd);
  if (status != 0)
    fail("cannot fsync the folder after writing", file);
}

}  // namespace

void write_file_atomically(const std::filesystem::path& file,
                           std::span<const unsigned char> bytes) {
  const std::filesystem::path temporary = temporary_name(file);
  try {
    write_temporary(temporary, bytes, file);
    if (::rename(temporary.c_str(), file.c_str()) != 0)
      fail("cannot rename the temporary file onto", file);
  } catch (...) {
    std::error_code ignored;
    std::filesystem::remove(temporary, ignored);
    throw;
  }
  const std::filesystem::path folder = file.parent_path().empty() ? "." : file.parent_path();
  sync_folder(folder, file);
}

void write_file_atomically(const std::filesystem::path& file, std::string_view bytes) {
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
  write_file_atomically(file, std::span<const unsigned char>(data, bytes.size()));
}

}  // namespace horizon::pipeline
