#!/usr/bin/env bash
# horizond --all-off: a sim relay state file left with lamps on (as after a
# kill -9) reads all off afterwards; a rig whose relay device is missing exits
# non-zero naming the device and the config path; without a config horizond
# says it needs one; --guardian (horizond's own lamp guardian) refuses to run
# by hand.
#   usage: all_off.sh HORIZON_BINARY SOURCE_DIR HORIZOND_BINARY
set -euo pipefail
source_dir=${2:?usage: all_off.sh HORIZON_BINARY SOURCE_DIR HORIZOND_BINARY}
horizond=${3:?usage: all_off.sh HORIZON_BINARY SOURCE_DIR HORIZOND_BINARY}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# shellcheck source=lib/run.bash
source "$(dirname "$0")/lib/run.bash"
# shellcheck disable=SC2034  # run() in lib/run.bash runs $horizon
horizon=$horizond

state="$work/relays.state"
sed "s|\"state_file\": \"[^\"]*\"|\"state_file\": \"$state\"|" \
  "$source_dir/config/rig.sim.json" >"$work/rig.json"
grep -qF "$state" "$work/rig.json" || fail "could not point the sim config at $state"

echo "a state file left with NE and W on reads all off after --all-off"
printf '{"channels":[false,true,false,false,false,false,true,false],"format":"horizon-sim-relays/1"}\n' >"$state"
run 0 --all-off --config "$work/rig.json"
expect_line "every relay channel switched off"
expect_line "$work/rig.json"
expect_line "lamp NE (channel 1): off, read back off"
expect_line "lamp W (channel 6): off, read back off"
grep -q true "$state" && fail "the state file still has a lamp on: $(cat "$state")"
[ "$(grep -o false "$state" | wc -l)" -eq 8 ] || fail "expected 8 channels off: $(cat "$state")"

echo "running it again is harmless"
run 0 --all-off --config "$work/rig.json"

echo "a GPIO rig on a machine without its chip fails, naming the chip and the config"
run 1 --all-off --config "$source_dir/config/rig.gpio-v4l2.json"
expect_line "cannot switch the lamps off"
expect_line "$source_dir/config/rig.gpio-v4l2.json: relays.gpio.chip:"
expect_line "'gpiochip0'"

echo "a USB relay rig without its board fails, naming the board and the config"
run 1 --all-off --config "$source_dir/config/rig.usbrelay-libcamera.json"
expect_line "$source_dir/config/rig.usbrelay-libcamera.json: relays.usb-hid.serial:"
expect_line "16c0:05df"

echo "an invalid config exits 2 naming the file"
run 2 --all-off --config "$work/missing.json"
expect_line "$work/missing.json"

echo "without a config horizond says what it needs"
run 2
expect_line "needs the rig config: horizond --config RIG.json"
run 2 --all-off
expect_line "--all-off needs the rig config"

echo "horizond --guardian is horizond's own: run by hand (no link on fd 3) it refuses"
run 2 --guardian --config "$work/rig.json" 3<&-
expect_line "--guardian is how horizond starts its own lamp guardian; it is not run by hand"

echo "all horizond --all-off checks passed"
