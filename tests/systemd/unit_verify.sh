#!/usr/bin/env bash
# `systemd-analyze verify` on horizond.service, configured with its ExecStart=
# pointing at the built horizond (or a stand-in until the daemon target exists).
# verify exits 0 on an unknown key or a bad value (it only warns), so every line
# it prints about the unit counts as a failure; a broken copy shows that this
# check does see such a line.
#   unit_verify.sh SOURCE_DIR [BUILT_HORIZOND]
set -euo pipefail
# shellcheck source=lib.sh source-path=SCRIPTDIR
source "$(dirname "$0")/lib.sh"
root=${1:?usage: unit_verify.sh SOURCE_DIR [BUILT_HORIZOND]}
horizond=${2:-}
template="$root/systemd/horizond.service.in"
need_tool systemd-analyze systemd

if [ -n "$horizond" ]; then
  [ -x "$horizond" ] || fail "$horizond does not exist: build the horizond target first"
  bindir=$(dirname "$horizond")
  echo "verifying against the built $horizond"
else
  bindir="$scratch/bin"
  make_stand_in "$bindir"
  echo "NOTE: the build has no horizond target yet: verifying against a stand-in executable"
fi

# Prints every diagnostic systemd-analyze verify gives for DIR/horizond.service.
diagnostics_for() {
  local output status=0
  output=$(cd "$1" && systemd-analyze verify ./horizond.service 2>&1) || status=$?
  grep -F 'horizond.service' <<<"$output" || true
  [ "$status" -eq 0 ] || echo "systemd-analyze verify exited with $status"
}

mkdir -p "$scratch/good" "$scratch/broken"
configure_unit "$template" "$bindir" "$scratch/doc" >"$scratch/good/horizond.service"
found=$(diagnostics_for "$scratch/good")
[ -z "$found" ] || fail "systemd-analyze verify complains about horizond.service:
$found"
echo "systemd-analyze verify: horizond.service is clean"

# The same unit with a misspelt key: verify must report it, or this test checks nothing.
sed 's/^\[Service\]$/[Service]\nWatchdogSecs=30s/' "$scratch/good/horizond.service" \
  >"$scratch/broken/horizond.service"
found=$(diagnostics_for "$scratch/broken")
grep -q "Unknown key 'WatchdogSecs'" <<<"$found" ||
  fail "systemd-analyze verify did not report a misspelt key, so it proves nothing here: $found"
echo "systemd-analyze verify reports a misspelt key in a broken copy, as it should"
