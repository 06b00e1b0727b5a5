#!/usr/bin/env bash
# `horizon relight` on a copy of the checked-in tiny maps folder (16x12 px,
# tests/data/maps/tiny): directional and positional lights give a 16-bit grey
# PNG of the maps' size, --mask an 8-bit one; an existing file is kept unless
# --force; a bad light is a command-line error (exit 2) and maps without
# horizon maps fail (exit 1), and neither writes anything.
#   usage: relight.sh HORIZON_BINARY SOURCE_DIR
set -euo pipefail
horizon=${1:?usage: relight.sh HORIZON_BINARY SOURCE_DIR}
source_dir=${2:?usage: relight.sh HORIZON_BINARY SOURCE_DIR}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# shellcheck source=lib/run.bash
source "$(dirname "$0")/lib/run.bash"

# expect_png FILE WIDTH HEIGHT BIT_DEPTH: FILE is a greyscale PNG of that size and depth
# (read from its IHDR chunk: width and height at bytes 16-23, depth 24, colour type 25).
expect_png() {
  local file=$1 header
  [ -f "$file" ] || fail "$file was not written"
  [ "$(od -An -c -j1 -N3 "$file" | tr -d ' ')" = "PNG" ] || fail "$file is not a PNG"
  header=$(od -An -tu1 -j16 -N10 "$file" | tr -s ' ' | sed 's/^ //')
  read -r -a b <<<"$header"
  local width=$(((b[0] << 24) | (b[1] << 16) | (b[2] << 8) | b[3]))
  local height=$(((b[4] << 24) | (b[5] << 16) | (b[6] << 8) | b[7]))
  [ "$width"x"$height" = "$2x$3" ] || fail "$file is ${width}x$height px, expected $2x$3"
  [ "${b[8]}" -eq "$4" ] || fail "$file is ${b[8]}-bit, expected $4-bit"
  [ "${b[9]}" -eq 0 ] || fail "$file has colour type ${b[9]}, expected 0 (greyscale)"
}

nothing_written() {
  [ ! -e "$1" ] || fail "$1 was written although the command failed"
  if compgen -G "$(dirname "$1")/.*.tmp-*" >/dev/null; then fail "a temporary file was left"; fi
}

cp -r "$source_dir/tests/data/maps/tiny" "$work/maps"

echo "a directional light gives a 16-bit image of the maps' size"
run 0 relight "$work/maps" --azimuth 30 --elevation 40 -o "$work/lit.png"
expect_line "relit image written to $work/lit.png (16x12 px, 16-bit)"
expect_line "% of the pixels in cast shadow"
expect_png "$work/lit.png" 16 12 16

echo "an existing file is kept without --force"
before=$(sha256sum "$work/lit.png")
run 1 relight "$work/maps" --azimuth 200 --elevation 10 -o "$work/lit.png"
expect_line "already exists"
[ "$(sha256sum "$work/lit.png")" = "$before" ] || fail "the existing file was changed"
run 0 relight "$work/maps" --azimuth -160 --elevation 10 --soft-edge 5 --ambient 0.1 \
  -o "$work/lit.png" --force
expect_png "$work/lit.png" 16 12 16

echo "a positional light"
run 0 relight "$work/maps" --position -350,350,495 -o "$work/lamp.png"
expect_png "$work/lamp.png" 16 12 16

echo "--mask writes the 8-bit cast-shadow mask"
run 0 relight "$work/maps" --azimuth 90 --elevation 5 --mask -o "$work/mask.png"
expect_line "cast-shadow mask written to $work/mask.png (16x12 px, 8-bit)"
expect_png "$work/mask.png" 16 12 8

echo "a bad light is a command-line error"
run 2 relight "$work/maps" --position 1,2 -o "$work/bad.png"
expect_line "expected X,Y,Z in mm"
nothing_written "$work/bad.png"
run 2 relight "$work/maps" --position 1,2,z -o "$work/bad.png"
expect_line "expected X,Y,Z in mm"
run 2 relight "$work/maps" --position 0,0,-5 -o "$work/bad.png"
expect_line "above the target plane"
run 2 relight "$work/maps" --azimuth 10 --elevation 0 -o "$work/bad.png"
expect_line "expected an elevation above 0 and at most 90 degrees"
run 2 relight "$work/maps" --azimuth 10 -o "$work/bad.png"
expect_line "--azimuth requires --elevation"
run 2 relight "$work/maps" -o "$work/bad.png"
expect_line "give a directional light with --azimuth and --elevation"
run 2 relight "$work/maps" --position 0,0,100 --azimuth 10 --elevation 20 -o "$work/bad.png"
expect_line "excludes"
run 2 relight "$work/maps" --azimuth 10 --elevation 20 -o "$work/bad.tif"
expect_line "name it *.png"
nothing_written "$work/bad.png"

echo "maps without horizon maps, or no maps at all, fail"
cp -r "$work/maps" "$work/bare"
perl -0pi -e 's/"directions": \[.*?\]/"directions": []/s' "$work/bare/maps.json"
grep -q '"directions": \[\]' "$work/bare/maps.json" || fail "could not edit directions"
rm -r "$work/bare/horizon"
run 1 relight "$work/bare" --azimuth 10 --elevation 20 -o "$work/bad.png"
expect_line "lack the horizon map(s) of N NE E SE S SW W NW"
nothing_written "$work/bad.png"
mkdir "$work/empty"
run 1 relight "$work/empty" --azimuth 10 --elevation 20 -o "$work/bad.png"
expect_line "not a sound maps folder"
nothing_written "$work/bad.png"

echo "relight: 6 passed, 0 failed"
