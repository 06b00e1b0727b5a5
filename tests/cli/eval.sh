#!/usr/bin/env bash
# `horizon eval` end to end on a small noise-free bench: the table has a row
# per group of lights and a column per map set, the report holds every key,
# the true horizon maps predict the true shadows well, and an existing report
# is kept unless --force.
#   usage: eval.sh HORIZON_BINARY SOURCE_DIR
set -euo pipefail
horizon=${1:?usage: eval.sh HORIZON_BINARY SOURCE_DIR}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# shellcheck source=lib/run.bash
source "$(dirname "$0")/lib/run.bash"

# cell ROW_LABEL COLUMN [TABLE]: a cell of a table row (columns 1..4), of the
# first table ("IoU/missed/false") or, with TABLE 2, of the shadow lengths'.
cell() {
  local line
  line=$(grep -F -- "$1" "$work/table" | sed -n "${3:-1}p")
  [ -n "$line" ] || fail "no table row: $1"
  # Cells hold no spaces; the label does.
  echo "$line" | awk -v c="$2" '{ print $(NF - 4 + c) }'
}

# at_least VALUE FLOOR WHAT
at_least() {
  awk -v v="$1" -v f="$2" 'BEGIN { exit !(v != "n/a" && v + 0 >= f) }' ||
    fail "$3: $1, expected at least $2"
}

echo "eval a small noise-free session"
run 0 eval --scene small-objects --noise none --seed 3 --size 400x300 --report "$work/report.json"
grep -v '^eval' "$work/out" >"$work/table"
expect_line "scene small-objects, noise none, seed 3, 400x300"
expect_line "cast-shadow IoU / missed / false        captured        highest         first           baseline        truth"
for row in "captured lamps (8, positional)" "novel 20° (8 azimuths)" "novel 30° (8 azimuths)" \
  "novel 60° (8 azimuths)" "novel 45° between (8 azimuths)" "novel lights (all 32)"; do
  expect_line "$row"
done
expect_line "shadow length error % (runs)            captured        highest         first           baseline        truth"
expect_line "normals: median"
expect_line "px lit by ≥3 lamps"
expect_line "runtime: geometry"
expect_line "report written to $work/report.json"

echo "the true horizon maps predict the true cast shadows"
# Measured: 0.87 at the captured lamps, 0.82 over the novel lights (400x300,
# seed 3); below 1 through the interpolation between the 8 directions.
truth=$(cell "captured lamps (8, positional)" 4)
at_least "${truth%%/*}" 0.80 "truth IoU at the captured lamps"
truth=$(cell "novel lights (all 32)" 4)
at_least "${truth%%/*}" 0.78 "truth IoU at the novel lights"
# The pipeline's maps under both ridge rules (measured 0.79 at the captured lamps).
for column in 1 2; do
  captured=$(cell "captured lamps (8, positional)" $column)
  at_least "${captured%%/*}" 0.6 "captured IoU (column $column) at the captured lamps"
done
baseline=$(cell "novel lights (all 32)" 3)
at_least "${baseline%%/*}" 0.0 "baseline IoU at the novel lights"

echo "the true maps measure their shadows' lengths within a fifth"
# The median relative error of the runs at the captured lamps, e.g. "7%(412)".
truth=$(cell "captured lamps (8, positional)" 4 2)
runs=${truth#*(}
awk -v v="${truth%%%*}" -v r="${runs%)}" 'BEGIN { exit !(v <= 20 && r >= 50) }' ||
  fail "truth shadow length error at the captured lamps: $truth, expected at most 20% over 50 runs"

echo "the report holds every figure"
[ -s "$work/report.json" ] || fail "no report"
for key in '"format": "horizon-eval/1"' '"scene": "small-objects"' '"noise": "none"' '"seed": 3' \
  '"width": 400' '"height": 300' '"pipeline"' '"version"' '"parameters"' '"map_sets"' \
  '"lights"' '"groups"' '"normals"' '"median_deg"' '"p95_deg"' '"timings"' '"iou"' '"missed"' \
  '"false"' '"length_error"' '"length_runs"' '"NNE el 45"' '"novel-45-between"' '"position_mm"' '"baseline"' '"truth"'; do
  grep -qF -- "$key" "$work/report.json" || fail "report has no $key"
done
lights=$(grep -c '"compared_px"' "$work/report.json")
[ "$lights" -eq 40 ] || fail "report has $lights lights, expected 40"

echo "a dome capture of the coin, processed without its white references"
run 0 eval --scene coin-on-foam --rig dome --no-white --dome-lights 8 --seed 2 --size 320x240 \
  --report "$work/coin.json"
expect_line "scene coin-on-foam, noise realistic, seed 2, 320x240"
expect_line "dome: 8 more lights beyond the eight, every one processed"
expect_line "no white reference: each lamp's field was estimated from the targets"
grep -qF '"white_reference": "none"' "$work/coin.json" || fail "the coin's report does not say it had no white"

echo "an existing report is kept without --force"
cp "$work/report.json" "$work/before.json"
run 1 eval --scene small-objects --noise none --seed 3 --size 400x300 --report "$work/report.json"
expect_line "already exists"
cmp -s "$work/report.json" "$work/before.json" || fail "the report was changed"
run 0 eval --scene small-objects --noise none --seed 3 --size 400x300 --report "$work/report.json" \
  --force
expect_line "report written to"

echo "bad options are refused"
run 2 eval --scene no-such-scene --report "$work/x.json"
run 2 eval --scene small-objects --noise loud --report "$work/x.json"
run 2 eval --scene small-objects
[ ! -e "$work/x.json" ] || fail "a report was written for bad options"

echo "eval: 5 passed, 0 failed"
