#pragma once

// Session and calibration ids: folder names under the state directory, so
// they are also what stands between an API request and path traversal.

#include <chrono>
#include <optional>
#include <string>
#include <string_view>

namespace horizon::daemon {

inline constexpr std::size_t kMaxIdLength = 128;

// Why `id` cannot name a session or calibration, or nothing when it can: it
// must be 1..128 characters of [A-Za-z0-9._-], must not start with '.' (the
// store's own staging folders are hidden) and must not contain "..".
std::optional<std::string> id_problem(std::string_view id);
bool valid_id(std::string_view id);
// Throws StoreError(InvalidId) "\"../x\" is not a valid session id: ..." unless valid.
void require_valid_id(std::string_view id, const char* kind);

// "2026-12-14T103107-small-objects" (UTC), or "2026-12-14T103107" for an
// empty name. Throws StoreError(InvalidId) when the result is not a valid id.
std::string make_id(std::chrono::system_clock::time_point when, std::string_view name);

// ISO 8601 UTC to the second, "2026-12-14T10:31:07Z", as session.json's `created`.
std::string iso_utc(std::chrono::system_clock::time_point when);
// The inverse (fractional seconds ignored); nothing when `text` is not of that form.
std::optional<std::chrono::system_clock::time_point> parse_iso_utc(std::string_view text);

}  // namespace horizon::daemon
