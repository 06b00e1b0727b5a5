#!/usr/bin/env bash
# JSON nested 100,000 deep or holding a number beyond a double's range, in
# every file the tools read: the rig config (check-config, horizond, horizond
# --all-off), session.json (inspect, process), maps.json (inspect) and a scene
# file (synth). Each is refused with the file, the line and column and the
# reason, never a crash (issue 14, defects 4 and 5).
#   usage: hostile_json.sh HORIZON_BINARY SOURCE_DIR HORIZOND_BINARY
set -euo pipefail
horizon=${1:?usage: hostile_json.sh HORIZON_BINARY SOURCE_DIR HORIZOND_BINARY}
source_dir=${2:?usage: hostile_json.sh HORIZON_BINARY SOURCE_DIR HORIZOND_BINARY}
horizond=${3:?usage: hostile_json.sh HORIZON_BINARY SOURCE_DIR HORIZOND_BINARY}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# shellcheck source=lib/run.bash
source "$(dirname "$0")/lib/run.bash"

deep=$(head -c 100000 /dev/zero | tr '\0' '[')$(head -c 100000 /dev/zero | tr '\0' ']')
deeper_than_64="arrays and objects nested deeper than 64 levels"
too_large="the number 1e309 is too large"

# with FILE TEXT REPLACEMENT OUT: FILE with its first TEXT replaced, into OUT.
with() {
  local text
  text=$(<"$1")
  [[ $text == *"$2"* ]] || fail "$1 has no $2"
  printf '%s\n' "${text/"$2"/"$3"}" >"$4"
}

expect_no_nlohmann_tag() {
  if grep -q "json.exception" "$work/out"; then fail "nlohmann's tag shown"; fi
}

echo "check-config: a position nested 100,000 deep, a gain of 1e309"
lamp_n='"position_mm": [0.0, 495.0, 495.0]'
with "$source_dir/config/rig.sim.json" "$lamp_n" "\"position_mm\": $deep" "$work/deep-rig.json"
run 2 check-config "$work/deep-rig.json"
expect_line "$work/deep-rig.json: 1 error"
expect_line "invalid JSON at line 5, column 96: $deeper_than_64"
with "$source_dir/config/rig.sim.json" '"gain": 1.0' '"gain": 1e309' "$work/huge-rig.json"
run 2 check-config "$work/huge-rig.json"
expect_line "$work/huge-rig.json: 1 error"
expect_line "invalid JSON at line 21, column 13: $too_large"
expect_no_nlohmann_tag

echo "horizond refuses the same configs, naming the file: exit 1 (--all-off: 2)"
horizon=$horizond
for rig in deep-rig huge-rig; do
  run 1 --config "$work/$rig.json"
  expect_line "horizond: $work/$rig.json: 1 error"
  expect_line "invalid JSON at line"
  expect_no_nlohmann_tag
  run 2 --all-off --config "$work/$rig.json"
  expect_line "$work/$rig.json"
  expect_line "invalid JSON at line"
done
horizon=${1}

echo "inspect and process: session.json nested 100,000 deep, or with 1e309"
for kind in deep huge; do
  cp -r "$source_dir/tests/data/sessions/tiny" "$work/$kind-session"
done
# A homography that is not a matrix is quoted in the message: that dump recursed.
with "$source_dir/tests/data/sessions/tiny/session.json" '"geometry": {' \
  "\"geometry\": {\"homography_px_to_mm\": $deep," "$work/deep-session/session.json"
with "$source_dir/tests/data/sessions/tiny/session.json" '"gain": 1.5' '"gain": 1e309' \
  "$work/huge-session/session.json"
for kind in deep huge; do
  # The homography's 63rd `[` is the 65th level (after the root and geometry).
  if [ $kind = deep ]; then where="line 12, column 101" reason=$deeper_than_64; fi
  if [ $kind = huge ]; then where="line 5, column 13" reason=$too_large; fi
  run 1 inspect "$work/$kind-session"
  expect_line "not a sound session folder"
  expect_line "session.json: invalid JSON at $where: $reason"
  run 1 process "$work/$kind-session" --out "$work/$kind-maps"
  expect_line "session.json: invalid JSON at $where: $reason"
  expect_no_nlohmann_tag
  [ ! -e "$work/$kind-maps" ] || fail "process wrote maps from a refused session"
done

echo "inspect: maps.json nested 100,000 deep, or with 1e309"
for kind in deep huge; do
  cp -r "$source_dir/tests/data/maps/tiny" "$work/$kind-maps"
done
with "$source_dir/tests/data/maps/tiny/maps.json" '"homography_px_to_mm": [' \
  "\"homography_px_to_mm\": $deep, \"was\": [" "$work/deep-maps/maps.json"
with "$source_dir/tests/data/maps/tiny/maps.json" '"albedo_scale": 2.0' \
  '"albedo_scale": 1e309' "$work/huge-maps/maps.json"
run 1 inspect "$work/deep-maps"
expect_line "maps.json: invalid JSON at line 50, column 89: $deeper_than_64"
run 1 inspect "$work/huge-maps"
expect_line "maps.json: invalid JSON at line 3, column 21: $too_large"

echo "synth: a scene file nested 100,000 deep, or with 1e309"
printf '{"name": "deep", "solids": [{"type": "box", "size_mm": %s}]}\n' "$deep" >"$work/deep-scene.json"
printf '{"name": "huge",\n "background_albedo": 1e309}\n' >"$work/huge-scene.json"
run 1 synth --scene "$work/deep-scene.json" --out "$work/deep-synth" --size 32x24
expect_line "$work/deep-scene.json: invalid JSON at line 1, column 117: $deeper_than_64"
run 1 synth --scene "$work/huge-scene.json" --out "$work/huge-synth" --size 32x24
expect_line "$work/huge-scene.json: invalid JSON at line 2, column 23: $too_large"
expect_no_nlohmann_tag

echo "every hostile file was refused with its place and reason"
