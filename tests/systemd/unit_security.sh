#!/usr/bin/env bash
# `systemd-analyze security --offline=true` on horizond.service: the overall
# exposure must not exceed the floor measured when the unit was written
# (docs/systemd.md records it), and the only settings it marks as exposed must be
# the ones docs/systemd.md explains. A newer systemd may add checks: re-measure,
# then update both numbers and docs/systemd.md together.
#   unit_security.sh SOURCE_DIR
set -euo pipefail
# shellcheck source=lib.sh source-path=SCRIPTDIR
source "$(dirname "$0")/lib.sh"
root=${1:?usage: unit_security.sh SOURCE_DIR}
need_tool systemd-analyze systemd

# Measured with systemd 252 (Debian bookworm): 1.4 "OK". In tenths, as --threshold takes it.
max_exposure_tenths=14
# What horizond needs and the docs justify: hardware, netlink and internet sockets,
# device groups, full /proc (see "What stays exposed" in docs/systemd.md).
accepted_exposures="DeviceAllow=
IPAddressDeny=
PrivateDevices=
PrivateNetwork=
PrivateUsers=
ProcSubset=
RestrictAddressFamilies=~AF_(INET|INET6)
RestrictAddressFamilies=~AF_NETLINK
RestrictAddressFamilies=~AF_UNIX
RootDirectory=/RootImage=
SupplementaryGroups=
UMask="

make_stand_in "$scratch/bin"
configure_unit "$root/systemd/horizond.service.in" "$scratch/bin" "$scratch/doc" \
  >"$scratch/horizond.service"

status=0
report=$(cd "$scratch" &&
  systemd-analyze security --offline=true --threshold="$max_exposure_tenths" ./horizond.service 2>&1) ||
  status=$?
score=$(sed -nE 's/.*Overall exposure level for horizond\.service: ([0-9]+\.[0-9]+).*/\1/p' <<<"$report")
[ -n "$score" ] || fail "systemd-analyze security printed no overall exposure level:
$report"
echo "overall exposure level: $score (floor $((max_exposure_tenths / 10)).$((max_exposure_tenths % 10)))"
[ "$status" -eq 0 ] || fail "exposure $score is above the floor: a hardening setting was lost or loosened
$(grep '✗' <<<"$report")"

# The names of the settings marked ✗, one a line.
exposed=$(grep '✗' <<<"$report" | sed -E 's/^✗ +//; s/ +[A-Z][a-z].*$//' | sort)
unexpected=$(comm -23 <(echo "$exposed") <(echo "$accepted_exposures" | sort))
[ -z "$unexpected" ] || fail "newly exposed (harden it, or justify it in docs/systemd.md and here):
$unexpected"
fixed=$(comm -13 <(echo "$exposed") <(echo "$accepted_exposures" | sort))
[ -z "$fixed" ] || fail "no longer exposed (good: remove it from the list here and from docs/systemd.md):
$fixed"
echo "exposed settings are exactly the $(wc -l <<<"$exposed") that docs/systemd.md justifies"
