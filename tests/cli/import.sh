#!/usr/bin/env bash
# `horizon import`: a session rendered by `horizon synth` stands in for a dome
# capture (its target images and an .lp of its lamp directions, with a comma
# decimal and a file name with spaces); the import is inspected and, with its
# white reference, processed. Bad light files fail with the file and line,
# bad command lines with exit 2, and a failed import writes nothing.
#   usage: import.sh HORIZON_BINARY SOURCE_DIR
set -euo pipefail
horizon=${1:?usage: import.sh HORIZON_BINARY SOURCE_DIR}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# shellcheck source=lib/run.bash
source "$(dirname "$0")/lib/run.bash"

run 0 synth --scene small-objects --out "$work/synth" --size 160x120 --seed 3
mkdir "$work/images"
for lamp in N NE E SE S SW W NW; do
  cp "$work/synth/target/$lamp.png" "$work/images/shot $lamp.png"
done
# The standard rig's lamps: 45 degrees up at the compass azimuths.
cat >"$work/dome.lp" <<'LP'
8
shot N.png 0 0,707107 0.707107
shot NE.png 0.5 0.5 0.707107
shot E.png 0.707107 0 0.707107
shot SE.png 0.5 -0.5 0.707107
shot S.png 0 -0.707107 0.707107
shot SW.png -0.5 -0.5 0.707107
shot W.png -0.707107 0 0.707107
shot NW.png -0.5 0.5 0.707107
LP
board=(--checkerboard "$work/synth/checkerboard.png" --inner-corners 9x6 --square-mm 30)

echo "an import without a white reference is a sound horizon-session/2 folder"
run 0 import "$work/images" --lights "$work/dome.lp" --out "$work/imported" "${board[@]}"
expect_line "images matched to lights by name"
expect_line "NE    shot NE.png                       45.0       45.0  (0.0 deg from NE)"
expect_line "session written to $work/imported (8 lamps, white reference: none)"
run 0 inspect "$work/imported"
expect_line "sound session folder"
expect_line "format    horizon-session/2, white reference none"
expect_line "camera    response linear, black level 0.0000, exposure unknown, gain unknown"
grep -q '"white_reference": "none"' "$work/imported/session.json" || fail "no white_reference"
grep -q '"source_file": "shot SW.png"' "$work/imported/session.json" || fail "no source_file"

echo "with the white reference it is processed"
mkdir "$work/white"
for lamp in N NE E SE S SW W NW; do
  cp "$work/synth/white/$lamp.png" "$work/white/shot $lamp.png"
done
run 0 import "$work/images" --lights "$work/dome.lp" --out "$work/with-white" "${board[@]}" \
  --white "$work/white" --distance-mm 700
run 0 process "$work/with-white" --out "$work/maps"
run 0 inspect "$work/maps"
expect_line "sound maps folder"

echo "bad light files name the file and line; nothing is written"
sed '4s/0.707107$/0.2/' "$work/dome.lp" >"$work/short.lp"
run 1 import "$work/images" --lights "$work/short.lp" --out "$work/bad" --mm-per-px 0.5
expect_line "short.lp:4: the direction (0.707107, 0, 0.2) has length 0.734847"
sed '1s/8/9/' "$work/dome.lp" >"$work/count.lp"
run 1 import "$work/images" --lights "$work/count.lp" --out "$work/bad" --mm-per-px 0.5
expect_line "count.lp:1: the file announces 9 lights but lists 8"
[ ! -e "$work/bad" ] || fail "a failed import left $work/bad"
ls -a "$work" | grep -q '^\.bad' && fail "a failed import left a staging folder"

echo "usage errors exit 2"
run 2 import "$work/images" --lights "$work/dome.lp" --out "$work/bad"
expect_line "--mm-per-px or --checkerboard"
run 2 import "$work/images" --lights "$work/dome.lp" --out "$work/bad" --mm-per-px 0.5 \
  --response gamma:-1
expect_line "expected srgb, linear or gamma:G"
run 2 import "$work/images" --lights "$work/dome.lp" --out "$work/bad" --pick some --mm-per-px 1
echo "ok"
