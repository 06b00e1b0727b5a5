#include "store_files.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <regex>
#include <sstream>

#include "horizon/daemon/store/store_error.hpp"
#include "horizon/pipeline/io/sha256.hpp"

namespace horizon::daemon::store_detail {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void io_failure(const std::string& what, const fs::path& path, int error) {
  const bool full = error == ENOSPC || error == EDQUOT;
  throw StoreError(full ? StoreErrorCode::DiskFull : StoreErrorCode::Io,
                   what + " " + path.string() + ": " + std::generic_category().message(error));
}

std::string abbreviated(const std::string& sha256) {
  return sha256.substr(0, 12) + "...";
}

// Hard links are refused across file systems (EXDEV), on file systems without
// them (EPERM, ENOTSUP) and past the link-count limit (EMLINK): a copy does.
bool copy_would_do(const std::error_code& error) {
  const int value = error.value();
  return value == EXDEV || value == EPERM || value == EMLINK || value == ENOTSUP ||
         value == EOPNOTSUPP;
}

}  // namespace

void sync_directory(const fs::path& folder) {
  const int fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0)
    io_failure("cannot open the folder", folder, errno);
  const int status = ::fsync(fd);
  const int error = errno;
  ::close(fd);
  if (status != 0)
    io_failure("cannot fsync the folder", folder, error);
}

void create_directories_durably(const fs::path& folder) {
  std::error_code error;
  if (fs::is_directory(folder, error))
    return;
  const fs::path parent = folder.parent_path();
  if (!parent.empty())
    create_directories_durably(parent);
  if (!fs::create_directory(folder, error) && error)
    io_failure("cannot create the folder", folder, error.value());
  sync_directory(parent.empty() ? fs::path(".") : parent);
}

void rename_durably(const fs::path& from, const fs::path& to) {
  std::error_code error;
  fs::rename(from, to, error);
  if (error)
    io_failure("cannot rename " + from.string() + " to", to, error.value());
  sync_directory(to.parent_path());
  if (from.parent_path() != to.parent_path())
    sync_directory(from.parent_path());
}

Bytes encode_png(const cv::Mat& image) {
  Bytes bytes;
  // zlib level 1: a 2 MP 16-bit camera frame encodes in 0.24 s instead of
  // 1.16 s at level 6 for 4 % more bytes (sensor noise does not compress),
  // so storing keeps up with the camera (docs/performance.md).
  const std::vector<int> settings{cv::IMWRITE_PNG_COMPRESSION, 1};
  if (!cv::imencode(".png", image, bytes, settings))
    throw StoreError(StoreErrorCode::ImageRejected, "OpenCV could not encode the image as PNG");
  return bytes;
}

Bytes read_file(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in)
    io_failure("cannot open", file, errno);
  // In blocks, not through istreambuf_iterator: an image is megabytes, and a
  // session links every calibration image, each read whole to check its hash.
  constexpr std::size_t kBlock = 1 << 16;
  Bytes bytes;
  std::error_code size_error;
  const std::uintmax_t size = fs::file_size(file, size_error);
  if (!size_error)
    bytes.reserve(static_cast<std::size_t>(size) + kBlock);  // the last read's block fits
  while (in) {
    const std::size_t used = bytes.size();
    bytes.resize(used + kBlock);
    in.read(reinterpret_cast<char*>(bytes.data() + used), static_cast<std::streamsize>(kBlock));
    bytes.resize(used + static_cast<std::size_t>(in.gcount()));
  }
  if (in.bad())
    io_failure("cannot read", file, errno);
  return bytes;
}

std::string manifest_label(const fs::path& folder, const std::string& file) {
  return folder.parent_path().filename().string() + "/" + folder.filename().string() + "/" + file;
}

std::string read_manifest_text(const fs::path& file, const std::string& label) {
  std::ifstream in(file, std::ios::binary);
  if (!in)
    throw StoreError(StoreErrorCode::Unreadable,
                     "cannot open " + label + ": " + std::generic_category().message(errno));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad())
    throw StoreError(StoreErrorCode::Unreadable,
                     "cannot read " + label + ": " + std::generic_category().message(errno));
  return text.str();
}

pipeline::ImageRef put_image(const DurableWriter& disk, const fs::path& folder,
                             const std::string& file, const Bytes& png,
                             const std::optional<pipeline::ImageRef>& recorded,
                             const std::string& what) {
  const std::string sha256 = pipeline::sha256_hex(png);
  const fs::path path = folder / file;
  if (recorded && recorded->sha256 == sha256)
    return *recorded;  // a retry of a write that was recorded
  if (recorded)
    throw StoreError(StoreErrorCode::ImageExists,
                     what + " is already stored (sha256 " + abbreviated(recorded->sha256) +
                         "); a different image (sha256 " + abbreviated(sha256) +
                         ") is refused so that the first capture is never lost");
  std::error_code error;
  if (fs::exists(path, error)) {
    const std::string on_disk = pipeline::sha256_file(path);
    if (on_disk == sha256)
      return {file, sha256};  // a retry of a write that reached the disk
    throw StoreError(StoreErrorCode::ImageExists,
                     what + ": a file with other bytes (sha256 " + abbreviated(on_disk) +
                         ") is already there; it is kept and the new image refused");
  }
  create_directories_durably(path.parent_path());
  disk.write(path, png, what);
  return {file, sha256};
}

bool link_or_copy(const HardLinker& linker, const DurableWriter& disk, const fs::path& from,
                  const fs::path& to, const std::string& sha256) {
  const Bytes bytes = read_file(from);
  if (pipeline::sha256_hex(bytes) != sha256)
    throw StoreError(StoreErrorCode::Damaged,
                     from.string() + " no longer holds the image its manifest records (sha256 " +
                         abbreviated(sha256) +
                         "); the calibration set is damaged: calibrate again");
  create_directories_durably(to.parent_path());
  const std::error_code error = linker.hard_link(from, to);
  if (!error) {
    sync_directory(to.parent_path());
    return false;
  }
  if (!copy_would_do(error))
    io_failure("cannot link " + from.string() + " as", to, error.value());
  disk.write(to, bytes, "a copy of " + from.string());
  return true;
}

fs::path move_aside(const fs::path& file) {
  fs::path aside = file.string() + ".orphan";
  std::error_code error;
  for (int n = 2; fs::exists(aside, error); ++n)
    aside = file.string() + ".orphan-" + std::to_string(n);
  rename_durably(file, aside);
  return aside;
}

bool is_leftover_temporary(const fs::path& file) {
  // The name pipeline/src/io/atomic_file.cpp gives its temporary files.
  static const std::regex kTemporary(R"(\..+\.tmp-[0-9]+-[0-9]+)");
  return std::regex_match(file.filename().string(), kTemporary);
}

std::string size_text(cv::Size size) {
  return std::to_string(size.width) + "x" + std::to_string(size.height) + " px";
}

std::optional<std::string> image_file_problem(const fs::path& file, cv::Size size) {
  cv::Mat image;
  try {
    image = cv::imread(file.string(), cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception&) {
    image.release();
  }
  if (image.empty())
    return "it cannot be decoded as an image (truncated or corrupt)";
  if (image.channels() != 1 || (image.depth() != CV_8U && image.depth() != CV_16U))
    return "it is not an 8- or 16-bit greyscale image";
  if (!size.empty() && image.size() != size)
    return "it is " + size_text(image.size()) + ", the capture's frames are " + size_text(size);
  return std::nullopt;
}

}  // namespace horizon::daemon::store_detail
