#include "horizon/daemon/app/token_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <optional>

#include "horizon/daemon/app/daemon.hpp"

namespace horizon::daemon {

namespace {

// A token is one line; anything bigger is the wrong file.
constexpr std::size_t kMaxTokenFileBytes = 4096;

std::string octal_mode(mode_t mode) {
  std::array<char, 8> text{};
  std::snprintf(text.data(), text.size(), "%04o", static_cast<unsigned>(mode & 07777));
  return text.data();
}

// Closes the descriptor on every way out.
class OpenFile {
 public:
  explicit OpenFile(int fd) : fd_(fd) {}
  ~OpenFile() { ::close(fd_); }
  OpenFile(const OpenFile&) = delete;
  OpenFile& operator=(const OpenFile&) = delete;
  int fd() const { return fd_; }

 private:
  int fd_;
};

int open_token_file(const std::string& file, const std::string& source) {
  // O_NONBLOCK: a FIFO put in the token's place must not stall the start-up.
  const int fd = ::open(file.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC | O_NOCTTY | O_NONBLOCK);
  if (fd >= 0) {
    return fd;
  }
  if (errno == ELOOP) {
    throw StartupFailure(source + ": api.token_file: " + file +
                         " is a symbolic link: point api.token_file at the file itself");
  }
  throw StartupFailure(source + ": api.token_file: cannot read " + file + " (" +
                       std::strerror(errno) + ")");
}

// What is wrong with the file as a place for a secret, if anything.
std::optional<std::string> file_problem(const struct stat& info, const std::string& file) {
  if (!S_ISREG(info.st_mode)) {
    return "is not a regular file: put the token in a plain file";
  }
  if (info.st_uid != 0 && info.st_uid != ::geteuid()) {
    return "is owned by uid " + std::to_string(info.st_uid) +
           ", neither root nor the user horizond runs as (uid " + std::to_string(::geteuid()) +
           "): chown root " + file;
  }
  const std::string mode = " (mode " + octal_mode(info.st_mode) + ")";
  const std::string fix = ": chmod 600 " + file + ", or 640 with group horizond";
  if ((info.st_mode & (S_IROTH | S_IWOTH)) == (S_IROTH | S_IWOTH)) {
    return "is readable and writable by other users" + mode + fix;
  }
  if ((info.st_mode & S_IROTH) != 0) {
    return "is readable by other users" + mode + fix;
  }
  if ((info.st_mode & S_IWOTH) != 0) {
    return "is writable by other users" + mode + fix;
  }
  if ((info.st_mode & S_IWGRP) != 0) {
    return "is writable by its group" + mode + ": chmod 640 " + file;
  }
  return std::nullopt;
}

std::string read_all(int fd, const std::string& where) {
  std::string text;
  std::array<char, 1024> chunk{};
  for (;;) {
    const ssize_t got = ::read(fd, chunk.data(), chunk.size());
    if (got < 0 && errno == EINTR) {
      continue;
    }
    if (got < 0) {
      throw StartupFailure(where + " cannot be read (" + std::strerror(errno) + ")");
    }
    if (got == 0) {
      return text;
    }
    text.append(chunk.data(), static_cast<std::size_t>(got));
    if (text.size() > kMaxTokenFileBytes) {
      throw StartupFailure(where + " is larger than 4 KiB: a token file holds the token alone");
    }
  }
}

std::string character_name(unsigned char c) {
  if (c == ' ') {
    return "a space";
  }
  if (c == '\t') {
    return "a tab";
  }
  std::array<char, 8> code{};
  std::snprintf(code.data(), code.size(), "0x%02X", static_cast<unsigned>(c));
  return (c >= 0x80 ? "a byte outside ASCII (" : "a control character (") +
         std::string(code.data()) + ")";
}

// What is wrong with the token itself, if anything.
std::optional<std::string> token_problem(const std::string& token, const std::string& file) {
  if (token.empty()) {
    return "is empty; put the token in it";
  }
  for (std::size_t i = 0; i < token.size(); ++i) {
    const auto c = static_cast<unsigned char>(token[i]);
    if (c > ' ' && c < 0x7F) {
      continue;
    }
    if (c == '\n' || c == '\r') {
      return "holds more than one line: the token must be a single line (one line end after it "
             "is fine); base64 -w0 writes one";
    }
    return "holds " + character_name(c) + " at character " + std::to_string(i + 1) +
           ": a client cannot send it; the token must be visible ASCII characters only";
  }
  if (token.size() < kMinTokenLength) {
    return "holds a token of " + std::to_string(token.size()) + " characters, too short to be " +
           "secret: use at least " + std::to_string(kMinTokenLength) +
           " random characters, e.g. (umask 0027; head -c 32 /dev/urandom | base64 > " + file + ")";
  }
  return std::nullopt;
}

}  // namespace

std::string read_token_file(const std::string& file, const std::string& source) {
  const std::string where = source + ": api.token_file: " + file;
  const OpenFile open(open_token_file(file, source));
  struct stat info {};
  if (::fstat(open.fd(), &info) != 0) {
    throw StartupFailure(where + " cannot be examined (" + std::strerror(errno) + ")");
  }
  if (const std::optional<std::string> problem = file_problem(info, file)) {
    throw StartupFailure(where + " " + *problem);
  }
  std::string token = read_all(open.fd(), where);
  while (!token.empty() && (token.back() == '\n' || token.back() == '\r')) {
    token.pop_back();
  }
  if (const std::optional<std::string> problem = token_problem(token, file)) {
    throw StartupFailure(where + " " + *problem);
  }
  return token;
}

}  // namespace horizon::daemon
