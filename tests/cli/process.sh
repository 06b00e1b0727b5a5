#!/usr/bin/env bash
# `horizon synth` -> `horizon process` end to end on a small simulated session:
# the maps folder is written and sound; an existing one is kept unless --force;
# bad sessions (missing checkerboard, board not found, all-dark reference) fail
# with a clear message and leave no maps folder, partial or otherwise.
#   usage: process.sh HORIZON_BINARY SOURCE_DIR
set -euo pipefail
horizon=${1:?usage: process.sh HORIZON_BINARY SOURCE_DIR}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# shellcheck source=lib/run.bash
source "$(dirname "$0")/lib/run.bash"

no_maps_left() {  # no_maps_left FOLDER: neither the folder nor a staging copy exists
  [ ! -e "$1" ] || fail "$1 was written although processing failed"
  if ls -a "$(dirname "$1")" | grep -q '\.partial-'; then fail "a partial maps folder was left"; fi
}

# A session whose copy we can break in different ways.
run 0 synth --scene small-objects --out "$work/session" --size 320x240 --noise realistic --seed 3
fresh() { rm -rf "$work/bad" && cp -r "$work/session" "$work/bad"; }

echo "process a sound session"
run 0 process "$work/session" --out "$work/maps"
expect_line "maps written to $work/maps"
expect_line "timings:"
expect_line "normals"
run 0 inspect "$work/maps"
expect_line "sound maps folder"

echo "the maps folder holds the 16 horizon maps of the height field"
for direction in N NNE NE ENE E ESE SE SSE S SSW SW WSW W WNW NW NNW; do
  [ -s "$work/maps/horizon/$direction.png" ] || fail "no horizon/$direction.png"
done
grep -q '"azimuth_deg": 135' "$work/maps/maps.json" || fail "maps.json lacks the SE direction"
expect_line "horizon"
[ ! -e "$work/maps/debug" ] || fail "debug/ written without --debug"

echo "--debug adds the per-lamp images and their summary"
run 0 process "$work/session" --out "$work/maps-debug" --debug
for lamp in N NE E SE S SW W NW; do
  for kind in threshold shadow labels ridges; do
    [ -s "$work/maps-debug/debug/$lamp-$kind.png" ] || fail "no debug/$lamp-$kind.png"
  done
done
grep -q '"ratio_threshold"' "$work/maps-debug/debug/summary.json" || fail "summary.json lacks thresholds"
run 0 inspect "$work/maps-debug"
expect_line "sound maps folder"

echo "an existing maps folder is kept without --force"
run 1 process "$work/session" --out "$work/maps"
expect_line "already exists"
run 0 process "$work/session" --out "$work/maps" --force
run 0 inspect "$work/maps"

echo "missing checkerboard image"
fresh
rm "$work/bad/checkerboard.png"
run 1 process "$work/bad" --out "$work/bad-maps"
expect_line "checkerboard.png"
no_maps_left "$work/bad-maps"

echo "checkerboard not found (session.json claims another board)"
fresh
perl -0pi -e 's/"inner_corners": \[[^]]*\]/"inner_corners": [7, 7]/s' "$work/bad/session.json"
grep -q '"inner_corners": \[7, 7\]' "$work/bad/session.json" || fail "could not edit inner_corners"
run 1 process "$work/bad" --out "$work/bad-maps"
expect_line "geometry: checkerboard with 7x7 inner corners not found"
no_maps_left "$work/bad-maps"

echo "all-dark white reference (dead lamp during calibration)"
fresh
cp "$work/bad/dark.png" "$work/bad/white/E.png"
old=$(sha256sum "$work/session/white/E.png" | cut -d' ' -f1)
new=$(sha256sum "$work/bad/white/E.png" | cut -d' ' -f1)
sed -i "s/$old/$new/" "$work/bad/session.json"
run 1 process "$work/bad" --out "$work/bad-maps"
expect_line "lamp E: the white reference is black"
no_maps_left "$work/bad-maps"

echo "every preset goes through synth and process"
for scene in small-objects plaster tall-boxes grooves white-reference checkerboard; do
  run 0 synth --scene "$scene" --out "$work/$scene" --size 320x240 --seed 4
  run 0 process "$work/$scene" --out "$work/$scene-maps"
  run 0 inspect "$work/$scene-maps"
  expect_line "sound maps folder"
  expect_line "size      320x240 px"
done

echo "process: 6 passed, 0 failed"
