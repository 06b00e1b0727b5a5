#!/usr/bin/env bash
# horizon hw-check: on the simulated bench every lamp is ok (one row per lamp,
# starting with its name, ending with its verdict) and all lamps are off after;
# on a rig whose devices are missing it fails at once, naming the device and
# the config path.
#   usage: hw_check.sh HORIZON_BINARY SOURCE_DIR [HORIZOND_BINARY]
set -euo pipefail
# shellcheck disable=SC2034  # run() in lib/run.bash runs $horizon
horizon=${1:?usage: hw_check.sh HORIZON_BINARY SOURCE_DIR}
source_dir=${2:?usage: hw_check.sh HORIZON_BINARY SOURCE_DIR}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# shellcheck source=lib/run.bash
source "$(dirname "$0")/lib/run.bash"

# The example sim rig, with its relay state in the scratch folder so parallel
# runs do not share one board.
state="$work/relays.state"
sed "s|\"state_file\": \"[^\"]*\"|\"state_file\": \"$state\"|" \
  "$source_dir/config/rig.sim.json" >"$work/rig.sim.json"

echo "the sim bench: 8 lamps, all ok, all off afterwards"
run 0 hw-check --config "$work/rig.sim.json"
expect_line "relays: sim relay bank (8 channels"
expect_line "camera: sim camera 1600x1200"
expect_line "lamp  channel  over dark  bright end  saturated  verdict"
for lamp in N NE E SE S SW W NW; do
  grep -qE "^$lamp +[0-7] .* ok$" "$work/out" || fail "no ok row for lamp $lamp"
done
[ "$(grep -cE '^(N|NE|E|SE|S|SW|W|NW) +[0-7] ' "$work/out")" -eq 8 ] || fail "expected 8 lamp rows"
grep -q true "$state" && fail "a lamp is still on: $(cat "$state")"

echo "a far too short exposure: too dark, with a suggestion, exit 1"
sed 's/"exposure_us": 20000/"exposure_us": 500/' "$work/rig.sim.json" >"$work/short.json"
run 1 hw-check --config "$work/short.json" --sim-size 320x240
grep -qE '^N +0 .* too dark \(try exposure [0-9]+ µs\)$' "$work/out" || fail "no too-dark row for N"
expect_line "set camera.exposure_us to"

echo "a GPIO + V4L2 rig on a machine without them fails at once, naming device and config"
run 1 hw-check --config "$source_dir/config/rig.gpio-v4l2.json"
expect_line "$source_dir/config/rig.gpio-v4l2.json: camera.v4l2.device:"
expect_line "/dev/video0"
grep -q "^lamp  channel" "$work/out" && fail "a table was printed for a rig that did not open"

echo "an invalid config exits 2"
run 2 hw-check --config "$work/missing.json"
expect_line "$work/missing.json"
run 2 hw-check --config "$work/rig.sim.json" --sim-size 10x10

echo "all hw-check checks passed"
