#!/usr/bin/env bash
# What the rest of horizon-capture relies on in systemd/: the settings the daemon
# and docs/systemd.md depend on, and that the unit, sysusers.d, tmpfiles.d, the
# udev rules and the example rig configs agree with each other.
#   unit_contract.sh SOURCE_DIR
set -euo pipefail
# shellcheck source=lib.sh source-path=SCRIPTDIR
source "$(dirname "$0")/lib.sh"
root=${1:?usage: unit_contract.sh SOURCE_DIR}
unit=$(settings "$root/systemd/horizond.service.in")
sysusers=$(settings "$root/systemd/sysusers.d/horizond.conf")
tmpfiles=$(settings "$root/systemd/tmpfiles.d/horizond.conf")
rules=$(settings "$root/systemd/udev/60-horizond.rules")

# The value of a setting that must appear exactly once.
value_of() {
  local count
  count=$(grep -cE "^$1=" <<<"$unit" || true)
  [ "$count" -eq 1 ] || fail "horizond.service must set $1= exactly once, not $count times"
  grep -E "^$1=" <<<"$unit" | sed "s/^$1=//"
}

expect() {
  local actual
  actual=$(value_of "$1")
  [ "$actual" = "$2" ] || fail "horizond.service: expected $1=$2, found $1=$actual"
}

# Issue 7's service contract: how systemd runs horizond and stops it.
expect Type notify
expect NotifyAccess main
expect ExecStart '@bindir@/horizond --config /etc/horizond/rig.json'
expect ExecStopPost '@bindir@/horizond --all-off --config /etc/horizond/rig.json'
expect WatchdogSec 30s
expect Restart on-failure
expect KillSignal SIGTERM
expect User horizond
expect Group horizond
expect SupplementaryGroups 'gpio video plugdev'
expect StateDirectory horizond
expect ConfigurationDirectory horizond
expect UMask 0027
expect PrivateDevices no
expect DevicePolicy closed
expect IPAddressAllow localhost
expect IPAddressDeny any
expect CapabilityBoundingSet ''
expect ProtectSystem strict
expect NoNewPrivileges yes
device_classes=$(grep -E '^DeviceAllow=' <<<"$unit" | sed 's/^DeviceAllow=//' | sort | tr '\n' ';')
[ "$device_classes" = "char-dma_heap rw;char-gpiochip rw;char-hidraw rw;char-media rw;char-usb_device rw;char-video4linux rw;" ] ||
  fail "horizond.service: unexpected DeviceAllow= set: $device_classes"
echo "horizond.service sets every setting issue 7 asks for"

# Seconds of a systemd time span as the unit writes them (45s, 2min, 1min 30s, 45).
seconds_of() {
  local span=$1 total=0 part
  for part in $span; do
    case "$part" in
      *min) total=$((total + ${part%min} * 60)) ;;
      *s) total=$((total + ${part%s})) ;;
      *[!0-9]*) fail "cannot read the time span '$span'" ;;
      *) total=$((total + part)) ;;
    esac
  done
  echo "$total"
}

# SIGTERM lets the current lamp finish: the stop timeout must outlast the longest
# lamp any example rig allows, with time left to write its image and session.json.
stop_timeout=$(value_of TimeoutStopSec)
stop_timeout=$(seconds_of "$stop_timeout")
write_margin=10
for config in "$root"/config/rig.*.json; do
  max_on_ms=$(grep -oE '"max_lamp_on_ms": *[0-9]+' "$config" | grep -oE '[0-9]+$') ||
    fail "$config has no timing.max_lamp_on_ms"
  [ $((max_on_ms / 1000 + write_margin)) -le "$stop_timeout" ] ||
    fail "TimeoutStopSec=${stop_timeout}s is too short for $(basename "$config"): a lamp may stay on ${max_on_ms} ms, plus ${write_margin}s to write"
done
echo "TimeoutStopSec=${stop_timeout}s outlasts the longest lamp of every example rig by ${write_margin}s or more"

# The user and groups the unit names are the ones sysusers.d creates.
supplementary_groups=$(value_of SupplementaryGroups)
grep -qE '^u\s+horizond\s+-\s+".*"\s+/var/lib/horizond\s+/usr/sbin/nologin$' <<<"$sysusers" ||
  fail "sysusers.d must create the system user horizond, home /var/lib/horizond (StateDirectory=), no login shell"
for group in $supplementary_groups; do
  grep -qE "^m\s+horizond\s+$group$" <<<"$sysusers" ||
    fail "SupplementaryGroups= names $group, but sysusers.d does not make horizond a member (m horizond $group)"
done
grep -qE '^g\s+gpio\s+-' <<<"$sysusers" || fail "sysusers.d must create the gpio group (Debian has none)"
echo "sysusers.d creates the user and every group the unit names"

# Every group the udev rules hand a device to is one horizond has.
udev_groups=$(grep -oE 'GROUP="[^"]*"' <<<"$rules" | sed -E 's/GROUP="(.*)"/\1/' | sort -u)
for group in $udev_groups; do
  grep -qw "$group" <<<"$supplementary_groups" ||
    fail "the udev rules give devices to the group $group, which horizond.service does not have"
done
echo "the udev rules use only groups horizond has"

# /etc/horizond: made readable to horizond by tmpfiles.d, with the mode the unit
# expects (systemd warns at every start when ConfigurationDirectoryMode differs).
config_mode=$(value_of ConfigurationDirectoryMode)
grep -qE "^d\s+/etc/horizond\s+$config_mode\s+root\s+horizond\s" <<<"$tmpfiles" ||
  fail "tmpfiles.d must create /etc/horizond as root:horizond with ConfigurationDirectoryMode=$config_mode"
echo "tmpfiles.d creates /etc/horizond as the unit expects it"
