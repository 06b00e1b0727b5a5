#pragma once

// api.token_file, checked before horizond trusts it: the bearer token every
// POST and DELETE must carry (docs/api.md). A token other users can read is no
// secret, one they can write (or a link they can repoint) is not the admin's,
// and one that no client can send would lock every client out without saying
// why: each is refused at start-up, in one line naming the file and what to do.

#include <cstddef>
#include <string>

namespace horizon::daemon {

// The shortest token accepted. A token is checked on every request with no
// limit on tries, so it must be beyond guessing: 16 random base64 characters
// are 96 bits; the recipe in docs/systemd.md makes 44.
inline constexpr std::size_t kMinTokenLength = 16;

// The token in `file`: a regular file, not a symbolic link (opened with
// O_NOFOLLOW, checked with fstat), owned by root or by the user horizond runs
// as, neither readable nor writable by other users nor writable by its group,
// holding one line of at least kMinTokenLength visible ASCII characters (line
// ends after it are dropped). StartupFailure (daemon.hpp) otherwise, reading
// "<source>: api.token_file: <file> <what is wrong>: <what to do>".
std::string read_token_file(const std::string& file, const std::string& source);

}  // namespace horizon::daemon
