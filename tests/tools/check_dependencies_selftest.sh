#!/usr/bin/env bash
# Shows that check_dependencies.sh fails when the two lists drift apart:
# a find call missing from tools/dependencies.txt, and a listed library
# that the build never finds.
set -euo pipefail
root=${1:?usage: check_dependencies_selftest.sh SOURCE_DIR}
checker="$(dirname "$0")/check_dependencies.sh"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

fresh_copy() {
  rm -rf "$work/tree" && mkdir -p "$work/tree/tools" "$work/tree/cmake"
  cp "$root/tools/dependencies.txt" "$work/tree/tools/"
  cp "$root/cmake/Dependencies.cmake" "$work/tree/cmake/"
}

expect_failure() {  # expect_failure WHAT EXPECTED_TEXT
  local output
  if output=$(bash "$checker" "$work/tree" 2>&1); then
    echo "FAIL: the checker passed although $1"
    exit 1
  fi
  if ! grep -qF "$2" <<<"$output"; then
    echo "FAIL: $1, but the checker did not say '$2'; it said:"
    echo "$output"
    exit 1
  fi
  echo "ok: $1 -> $2"
}

fresh_copy
bash "$checker" "$work/tree" >/dev/null || { echo "FAIL: the unmodified copy does not pass"; exit 1; }
echo "ok: the unmodified lists agree"

fresh_copy
sed -i '/^libspdlog-dev/d' "$work/tree/tools/dependencies.txt"
expect_failure "spdlog is found but no longer listed" "finds 'cmake spdlog' but tools/dependencies.txt does not list it"

fresh_copy
echo 'libfoo-dev             pkg-config  libfoo' >>"$work/tree/tools/dependencies.txt"
expect_failure "libfoo is listed but never found" "lists 'pkg-config libfoo' but cmake/Dependencies.cmake never finds it"

fresh_copy
sed -i 's/pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)/pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0 libudev)/' \
  "$work/tree/cmake/Dependencies.cmake"
expect_failure "a second pkg-config module is added to a call" "finds 'pkg-config libudev'"

echo "dependency check self-test: 4 passed, 0 failed"
