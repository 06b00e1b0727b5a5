#!/usr/bin/env bash
# systemd/udev/60-horizond.rules parses and says what docs/systemd.md claims.
# bookworm's udev (252) has no `udevadm verify` (it came in 254), so where it is
# missing the rules are checked here against udev(7)'s grammar: KEY[{attr}] OP
# "value", comma-separated, match keys with == or !=, assignment keys with
# =, += , -= or :=, at least one match and one assignment a rule. Broken copies
# show the check rejects what udev would.
#   udev_rules.sh SOURCE_DIR
set -euo pipefail
# shellcheck source=lib.sh source-path=SCRIPTDIR
source "$(dirname "$0")/lib.sh"
root=${1:?usage: udev_rules.sh SOURCE_DIR}
rules_file="$root/systemd/udev/60-horizond.rules"

match_only='ACTION|DEVPATH|KERNEL|KERNELS|SUBSYSTEM|SUBSYSTEMS|DRIVER|DRIVERS|ATTRS|TAGS|TEST|PROGRAM|RESULT|CONST'
assign_only='OWNER|GROUP|MODE|SECLABEL|RUN|LABEL|GOTO|IMPORT|OPTIONS'
either='NAME|SYMLINK|ATTR|SYSCTL|ENV|TAG'
needs_attr='ATTR|ATTRS|ENV|SYSCTL|CONST|SECLABEL'

# Prints one complaint a line for the rules file $1; prints nothing when it is sound.
complaints() {
  local number=0 line rule key attr op value matches assigns
  while IFS= read -r line || [ -n "$line" ]; do
    number=$((number + 1))
    [[ "$line" =~ ^[[:space:]]*(#|$) ]] && continue
    [[ "$line" == *\\ ]] && { echo "line $number: continued lines are not used here"; continue; }
    rule=$line matches=0 assigns=0
    while [ -n "$rule" ]; do
      if ! [[ "$rule" =~ ^[[:space:]]*([A-Z_]+)(\{[^}]+\})?[[:space:]]*(==|!=|\+=|-=|:=|=)[[:space:]]*\"([^\"]*)\"[[:space:]]*(,|$)(.*)$ ]]; then
        echo "line $number: cannot parse '$rule'"
        break
      fi
      key=${BASH_REMATCH[1]} attr=${BASH_REMATCH[2]} op=${BASH_REMATCH[3]} value=${BASH_REMATCH[4]}
      rule=${BASH_REMATCH[6]}
      [[ "${BASH_REMATCH[5]}" == "" && -n "$rule" ]] && echo "line $number: missing comma before '$rule'"
      if ! [[ "$key" =~ ^($match_only|$assign_only|$either)$ ]]; then
        echo "line $number: unknown key $key"
      elif [[ "$key" =~ ^($needs_attr)$ && -z "$attr" ]]; then
        echo "line $number: $key needs {attribute}"
      elif ! [[ "$key" =~ ^($needs_attr|IMPORT|RUN)$ ]] && [ -n "$attr" ]; then
        echo "line $number: $key takes no {attribute}"
      elif [[ "$op" == "==" || "$op" == "!=" ]]; then
        [[ "$key" =~ ^($assign_only)$ ]] && echo "line $number: $key is an assignment, not a match ($op)"
        matches=$((matches + 1))
      else
        [[ "$key" =~ ^($match_only)$ ]] && echo "line $number: $key is a match, not an assignment ($op)"
        assigns=$((assigns + 1))
      fi
      if [ "$key" = MODE ] && ! [[ "$value" =~ ^0[0-7]{3}$ ]]; then
        echo "line $number: MODE must be four octal digits, not '$value'"
      fi
      if [ "$key" = MODE ] && [[ "$value" =~ [1-7]$ ]]; then
        echo "line $number: MODE $value lets every user on the machine at the device"
      fi
      if [[ "$attr" =~ ^\{id(Vendor|Product)\}$ ]] && ! [[ "$value" =~ ^[0-9a-f]{4}$ ]]; then
        echo "line $number: $key$attr is compared with sysfs's four lower-case hex digits, not '$value'"
      fi
    done
    [ "$matches" -gt 0 ] || echo "line $number: a rule without a match applies to every device"
    [ "$assigns" -gt 0 ] || echo "line $number: a rule without an assignment does nothing"
  done <"$1"
}

if command -v udevadm >/dev/null && udevadm --help 2>&1 | grep -qw verify; then
  # Group names are not resolved: the gpio group exists only once sysusers.d ran.
  udevadm verify --resolve-names=never "$rules_file"
  echo "udevadm verify: $(basename "$rules_file") is clean"
else
  echo "NOTE: this udevadm has no verify command (or udev is not installed): checking the grammar here"
fi
found=$(complaints "$rules_file")
[ -z "$found" ] || fail "$(basename "$rules_file"):
$found"
echo "$(basename "$rules_file") follows udev's rule grammar"

# The broken copies the checker must reject, one rule each.
broken=(
  'SUBSYSTEM="gpio", GROUP="gpio", MODE="0660"'
  'SUBSYSTEM=="gpio", GROUP=="gpio", MODE="0660"'
  'SUBSYSTEM=="gpio" GROUP="gpio"'
  'SUBSYSTEM=="gpio", GROUP="gpio, MODE="0660"'
  'SUBSYSTEM=="gpio", ATTR=="x", GROUP="gpio"'
  'SUBSYSTEM=="gpio", GRUOP="gpio"'
  'SUBSYSTEM=="gpio", MODE="660"'
  'SUBSYSTEM=="gpio", MODE="0666"'
  'SUBSYSTEM=="usb", ATTR{idVendor}=="16C0", GROUP="plugdev"'
  'GROUP="gpio", MODE="0660"'
)
for rule in "${broken[@]}"; do
  printf '%s\n' "$rule" >"$scratch/broken.rules"
  [ -n "$(complaints "$scratch/broken.rules")" ] || fail "the grammar check accepts a broken rule: $rule"
done
echo "the grammar check rejects all ${#broken[@]} broken rules"

# What docs/systemd.md says the rules do.
expect_rule() {
  grep -qxF "$1" <(settings "$rules_file") || fail "$(basename "$rules_file") lacks the rule: $1"
}
expect_rule 'SUBSYSTEM=="gpio", KERNEL=="gpiochip[0-9]*", GROUP="gpio", MODE="0660"'
expect_rule 'SUBSYSTEM=="usb", ENV{DEVTYPE}=="usb_device", ATTR{idVendor}=="16c0", ATTR{idProduct}=="05df", GROUP="plugdev", MODE="0660"'
expect_rule 'SUBSYSTEM=="hidraw", ATTRS{idVendor}=="16c0", ATTRS{idProduct}=="05df", GROUP="plugdev", MODE="0660"'
expect_rule 'SUBSYSTEM=="dma_heap", GROUP="video", MODE="0660"'
echo "the rules give gpiochips to gpio, the 16c0:05df relay board to plugdev, DMA heaps to video"
