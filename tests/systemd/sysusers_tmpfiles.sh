#!/usr/bin/env bash
# systemd-sysusers and systemd-tmpfiles applied to scratch roots (--root) with
# horizond's files installed where they look: the user and groups come out as
# the unit needs them, on a Debian-like root (video and plugdev already there)
# and on a bare one; a second run changes nothing; /etc/horizond is created,
# and repaired, as root:horizond 0750.
#   sysusers_tmpfiles.sh SOURCE_DIR
set -euo pipefail
# shellcheck source=lib.sh source-path=SCRIPTDIR
source "$(dirname "$0")/lib.sh"
root=${1:?usage: sysusers_tmpfiles.sh SOURCE_DIR}
need_tool systemd-sysusers systemd
need_tool systemd-tmpfiles systemd
need_root "systemd-tmpfiles --root --create"

# new_root DIR [debian]: a root with horizond's files; "debian" adds Debian's base
# accounts with their fixed IDs (base-passwd: video 44, plugdev 46).
new_root() {
  mkdir -p "$1/etc" "$1/usr/lib/sysusers.d" "$1/usr/lib/tmpfiles.d"
  cp "$root/systemd/sysusers.d/horizond.conf" "$1/usr/lib/sysusers.d/horizond.conf"
  cp "$root/systemd/tmpfiles.d/horizond.conf" "$1/usr/lib/tmpfiles.d/horizond.conf"
  printf 'root:x:0:0:root:/root:/bin/bash\n' >"$1/etc/passwd"
  printf 'root:x:0:\n' >"$1/etc/group"
  if [ "${2:-}" = debian ]; then
    printf 'video:x:44:\nplugdev:x:46:\n' >>"$1/etc/group"
  fi
}

group_line() { grep -E "^$2:" "$1/etc/group" || fail "group $2 was not created in $1"; }

# check_accounts ROOT: the user and the memberships horizond.service relies on.
check_accounts() {
  local user uid group
  user=$(grep -E '^horizond:' "$1/etc/passwd") || fail "systemd-sysusers did not create the user horizond"
  IFS=: read -r _ _ uid _ _ home shell <<<"$user"
  { [ "$uid" -gt 0 ] && [ "$uid" -lt 1000 ]; } ||
    fail "horizond must be a system user (UID 1-999), got $uid"
  [ "$home" = /var/lib/horizond ] || fail "horizond's home must be its state directory, got $home"
  [ "$shell" = /usr/sbin/nologin ] || fail "horizond must have no login shell, got $shell"
  group_line "$1" horizond >/dev/null
  for group in gpio video plugdev; do
    group_line "$1" "$group" | grep -qE ':([^:]*,)?horizond(,|$)' ||
      fail "horizond is not a member of $group: $(group_line "$1" "$group")"
  done
}

debian="$scratch/debian"
new_root "$debian" debian
systemd-sysusers --root="$debian"
check_accounts "$debian"
[ "$(group_line "$debian" video | cut -d: -f3)" = 44 ] || fail "the existing video group was replaced"
[ "$(group_line "$debian" plugdev | cut -d: -f3)" = 46 ] || fail "the existing plugdev group was replaced"
before=$(cat "$debian/etc/passwd" "$debian/etc/group" | sha256sum)
systemd-sysusers --root="$debian"
[ "$(cat "$debian/etc/passwd" "$debian/etc/group" | sha256sum)" = "$before" ] ||
  fail "a second systemd-sysusers run changed the accounts"
echo "sysusers.d on a Debian-like root: user horizond, group gpio created, member of gpio video plugdev; rerun changes nothing"

bare="$scratch/bare"
new_root "$bare"
systemd-sysusers --root="$bare"
check_accounts "$bare"
echo "sysusers.d on a root without video and plugdev: both created, horizond a member"

# tmpfiles.d: /etc/horizond, owned by root and the horizond group of that root.
check_config_dir() {
  local gid
  gid=$(group_line "$debian" horizond | cut -d: -f3)
  [ "$(stat -c '%a %u %g' "$debian/etc/horizond")" = "750 0 $gid" ] ||
    fail "/etc/horizond should be 750 root:horizond($gid), is $(stat -c '%a %u:%g' "$debian/etc/horizond")"
}
systemd-tmpfiles --root="$debian" --create
check_config_dir
chmod 0777 "$debian/etc/horizond"
chown 0:0 "$debian/etc/horizond"
systemd-tmpfiles --root="$debian" --create
check_config_dir
echo "tmpfiles.d creates /etc/horizond as 0750 root:horizond and repairs a wrong mode and group"
