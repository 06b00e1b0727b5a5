#!/usr/bin/env bash
# `cmake --install --component horizon-systemd` into a staging root (DESTDIR):
# every file lands where systemd, systemd-sysusers, systemd-tmpfiles and udev
# look for it under that root (they find it by name, with no path given), the
# unit's ExecStart= names the installed horizond, the example rig configs go to
# the docs, and nothing is written to /etc (rig.json is the site's own file).
#   install.sh CMAKE_COMMAND BUILD_DIR
set -euo pipefail
# shellcheck source=lib.sh source-path=SCRIPTDIR
source "$(dirname "$0")/lib.sh"
cmake=${1:?usage: install.sh CMAKE_COMMAND BUILD_DIR}
build=${2:?usage: install.sh CMAKE_COMMAND BUILD_DIR}
need_tool systemd-analyze systemd
need_root "systemd-tmpfiles --root --create"

stage="$scratch/stage"
DESTDIR="$stage" "$cmake" --install "$build" --component horizon-systemd >"$scratch/install.log" ||
  fail "cmake --install failed: $(cat "$scratch/install.log")"
[ ! -e "$stage/etc" ] || fail "the install wrote to /etc: $(find "$stage/etc")"

# installed NAME UNDER: the one installed file called NAME below the directory UNDER.
installed() {
  local found
  found=$(find "$stage" -path "*$2/$1" -type f)
  [ "$(grep -c . <<<"$found")" -eq 1 ] || fail "expected one installed $2/$1, found: ${found:-none}"
  echo "${found#"$stage"}"
}
unit=$(installed horizond.service systemd/system)
rules=$(installed 60-horizond.rules udev/rules.d)
installed horizond.conf sysusers.d >/dev/null
installed horizond.conf tmpfiles.d >/dev/null
echo "installed: $unit, $rules, and horizond.conf in sysusers.d and tmpfiles.d"

case "$(dirname "$rules")" in
  /etc/udev/rules.d | /run/udev/rules.d | /usr/local/lib/udev/rules.d | /usr/lib/udev/rules.d | /lib/udev/rules.d) ;;
  *) fail "$rules is not in a directory udev reads (udev(7))" ;;
esac

# The unit's horizond must be where the install puts programs; a stand-in takes
# its place here, as the daemon's own install rule is another component.
execstart=$(sed -n 's/^ExecStart=\([^ ]*\) .*/\1/p' "$stage$unit")
[ -n "$execstart" ] || fail "the installed unit has no ExecStart="
grep -q "^ExecStopPost=$execstart --all-off " "$stage$unit" || fail "ExecStopPost= does not run the same horizond --all-off"
make_stand_in "$stage$(dirname "$execstart")"

# systemd resolves the unit by name and its ExecStart= inside the staging root;
# the root needs the standard targets the unit is ordered against.
mkdir -p "$stage/usr/lib/systemd/system"
cp -L /lib/systemd/system/*.target "$stage/usr/lib/systemd/system/"
found=$(systemd-analyze verify --root="$stage" horizond.service 2>&1) ||
  fail "systemd-analyze verify --root does not accept the installed unit: $found"
[ -z "$found" ] || fail "systemd-analyze verify --root complains about the installed unit: $found"
echo "systemd finds horizond.service by name in the staging root, and its ExecStart= $execstart"

# sysusers and tmpfiles read the installed files only if they sit where those look.
mkdir -p "$stage/etc"
printf 'root:x:0:0:root:/root:/bin/bash\n' >"$stage/etc/passwd"
printf 'root:x:0:\nvideo:x:44:\nplugdev:x:46:\n' >"$stage/etc/group"
systemd-sysusers --root="$stage" >/dev/null 2>&1
grep -q '^horizond:' "$stage/etc/passwd" || fail "systemd-sysusers did not find the installed sysusers.d file"
systemd-tmpfiles --root="$stage" --create --prefix=/etc/horizond
[ -d "$stage/etc/horizond" ] || fail "systemd-tmpfiles did not find the installed tmpfiles.d file"
echo "systemd-sysusers and systemd-tmpfiles find the installed files and create horizond and /etc/horizond"

docs=$(dirname "$(installed systemd.md doc/horizon-capture)")
for config in rig.gpio-v4l2.json rig.usbrelay-libcamera.json rig.sim.json; do
  [ -f "$stage$docs/examples/$config" ] || fail "the example $config is not installed in $docs/examples"
done
echo "example rig configs installed in $docs/examples"
