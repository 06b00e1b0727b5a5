#!/usr/bin/env bash
# `horizon synth` renders a session `horizon inspect` accepts, for every preset,
# with a ground-truth maps folder inside it; bad arguments fail clearly.
#   usage: synth.sh HORIZON_BINARY SOURCE_DIR
set -euo pipefail
horizon=${1:?usage: synth.sh HORIZON_BINARY SOURCE_DIR}
source_dir=${2:?usage: synth.sh HORIZON_BINARY SOURCE_DIR}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# shellcheck source=lib/run.bash
source "$(dirname "$0")/lib/run.bash"

for scene in small-objects plaster tall-boxes grooves white-reference checkerboard; do
  echo "synth $scene"
  run 0 synth --scene "$scene" --out "$work/$scene" --size 160x120 --seed 2
  expect_line "synth: [18/18] dark"
  run 0 inspect "$work/$scene"
  expect_line "sound session folder"
  expect_line "images    160x120 px greyscale, 16-bit (18 files)"
  expect_line "geometry  checkerboard checkerboard.png: 9x6 inner corners, 30.00 mm squares"
  run 0 inspect "$work/$scene/ground-truth"
  expect_line "sound maps folder"
  [ -f "$work/$scene/ground-truth/shadows/NW-cast.png" ] || fail "no true shadow masks"
done

echo "the same seed renders the same images"
run 0 synth --scene grooves --out "$work/again" --size 160x120 --seed 2
cmp -s "$work/grooves/target/E.png" "$work/again/target/E.png" || fail "target/E.png differs"

echo "the rig config gives the lamps and the camera"
run 0 synth --scene tall-boxes --out "$work/rig" --config "$source_dir/config/rig.sim.json" \
  --size 160x120 --noise none
run 0 inspect "$work/rig"
expect_line "NE       350.0     350.0     495.0"

echo "a scene described in JSON"
cat >"$work/desk.json" <<'JSON'
{"name": "desk", "extent_mm": [200, 150],
 "prints": [{"type": "text", "region_mm": [-90, 30, 80, 40]}],
 "solids": [{"type": "box", "center_mm": [20, -20], "size_mm": [30, 20], "height_mm": 10},
            {"type": "pit", "center_mm": [-40, -30], "radius_mm": 8, "depth_mm": 3}]}
JSON
run 0 synth --scene "$work/desk.json" --out "$work/desk" --size 160x120 --noise none
run 0 inspect "$work/desk/ground-truth"
expect_line "sound maps folder"
run 2 synth --scene "$work/missing.json" --out "$work/bad"

echo "bad arguments"
run 2 synth --scene small-objects --out "$work/bad" --size 16
run 2 synth --scene small-objects --out "$work/bad" --noise loud
run 2 synth --scene no-such-scene --out "$work/bad" --size 160x120
expect_line "unknown scene preset"
[ ! -e "$work/bad/session.json" ] || fail "a failed synth left a session behind"
echo "synth ok"
