# Shared by the tests of systemd/ (sourced, not run). Each test prints what it
# checked; a check that needs an absent tool exits 77, which ctest shows as skipped.

fail() {
  echo "FAIL: $*" >&2
  exit 1
}

skip() {
  echo "SKIP: $*" >&2
  exit 77
}

need_tool() {
  command -v "$1" >/dev/null ||
    skip "$1 is not installed (Debian package ${2:-$1}; tools/dev deps installs it)"
}

need_root() {
  [ "$(id -u)" -eq 0 ] || skip "$1 needs root (it creates files owned by other users)"
}

# A scratch directory removed when the test exits.
scratch=$(mktemp -d "${TMPDIR:-/tmp}/horizon-systemd-test.XXXXXX")
trap 'rm -rf "$scratch"' EXIT

# An executable that stands in for horizond where the unit needs one to exist
# (systemd-analyze verify checks ExecStart=) but none is built or installed.
make_stand_in() {
  mkdir -p "$1"
  printf '#!/bin/sh\n# stand-in for horizond: systemd-analyze only checks that it exists\nexit 0\n' >"$1/horizond"
  chmod 0755 "$1/horizond"
}

# horizond.service.in with its placeholders filled: configure_unit TEMPLATE BINDIR DOCDIR
configure_unit() {
  local configured
  configured=$(sed -e "s|@bindir@|$2|g" -e "s|@docdir@|$3|g" "$1")
  if grep -n '@[A-Za-z_]*@' <<<"$configured" >&2; then
    fail "$1 has a placeholder the tests do not fill (add it to configure_unit in tests/systemd/lib.sh)"
  fi
  printf '%s\n' "$configured"
}

# The settings of a unit or config file: comments and blank lines dropped.
settings() {
  grep -vE '^\s*([#;]|$)' "$1"
}
