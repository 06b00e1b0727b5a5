#!/usr/bin/env bash
# horizon check-config: every example rig config is valid (exit 0, summary on
# stdout); a broken copy exits 2 and names each problem by its JSON path.
#   $1  path of the horizon binary   $2  source directory
set -euo pipefail
horizon=${1:?usage: check_config.sh HORIZON_BINARY SOURCE_DIR}
source_dir=${2:?usage: check_config.sh HORIZON_BINARY SOURCE_DIR}

failures=0
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

pass() { echo "ok: $*"; }
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

# run FILE: sets status, and leaves stdout and stderr in $work/out and $work/err.
run() {
  status=0
  "$horizon" check-config "$@" >"$work/out" 2>"$work/err" || status=$?
}

expect_in_stderr() {  # expect_in_stderr TEXT
  if grep -qF -- "$1" "$work/err"; then
    pass "stderr names: $1"
  else
    fail "stderr lacks: $1"
    sed 's/^/    /' "$work/err"
  fi
}

for config in "$source_dir"/config/rig.*.json; do
  run "$config"
  if [ "$status" -eq 0 ] && grep -q 'valid. Rig "' "$work/out"; then
    pass "$(basename "$config") is valid: $(cut -c1-80 "$work/out")..."
  else
    fail "$(basename "$config") exited $status"
    cat "$work/out" "$work/err"
  fi
done

# A broken copy of the simulated bench, with one mistake per section.
sed -e 's/"position_mm": \[350.0, -350.0, 495.0\]/"position_mm": [350.0, -350.0]/' \
    -e 's/"fov_deg": 40/"fovv": 40/' \
    -e 's/"lamp_settle_ms": 200/"lamp_settle_ms": "200"/' \
    -e 's/"port": 8470/"port": 70000/' \
    -e 's/"relay_channel": 7/"relay_channel": 1/' \
    "$source_dir/config/rig.sim.json" >"$work/broken.json"
run "$work/broken.json"
if [ "$status" -eq 2 ]; then pass "broken copy exits 2"; else fail "broken copy exited $status"; fi
expect_in_stderr "5 errors"
expect_in_stderr "lamps[3].position_mm: expected 3 numbers, got 2"
expect_in_stderr "camera.sim.fovv: unknown key"
expect_in_stderr "timing.lamp_settle_ms: expected an integer, got a string"
expect_in_stderr "api.port: must be between 1 and 65535, got 70000"
expect_in_stderr "lamps[7].relay_channel: channel 1 is already used by lamp NE (lamps[1])"

printf '{\n  "format": "horizon-rig/1",\n  "name": \n}\n' >"$work/not-json.json"
run "$work/not-json.json"
if [ "$status" -eq 2 ]; then pass "invalid JSON exits 2"; else fail "invalid JSON exited $status"; fi
expect_in_stderr "invalid JSON at line 4, column 1"

run "$work/does-not-exist.json"
if [ "$status" -eq 2 ]; then pass "missing file exits 2"; else fail "missing file exited $status"; fi
expect_in_stderr "$work/does-not-exist.json"
expect_in_stderr "no such file"

status=0
"$horizon" check-config --help >"$work/out" 2>&1 || status=$?
if [ "$status" -eq 0 ] && grep -q "FILE" "$work/out"; then pass "--help works"; else fail "--help exited $status"; fi

run
if [ "$status" -eq 2 ]; then pass "no FILE exits 2"; else fail "no FILE exited $status"; fi

if [ "$failures" -gt 0 ]; then
  echo "$failures check(s) failed"
  exit 1
fi
echo "all check-config checks passed"
