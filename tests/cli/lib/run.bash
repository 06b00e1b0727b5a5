# Shared by the command-line tests (sourced, not run: ctest runs tests/cli/*.sh).
# Expects $horizon (the binary) and $work (a scratch folder) to be set.

fail() {
  echo "--- output of the last command:" >&2
  cat "$work/out" >&2
  echo "FAIL: $*" >&2
  exit 1
}

# run STATUS ARGS...: runs horizon ARGS, expects exit STATUS, keeps stdout and
# stderr in $work/out.
run() {
  local expected=$1 status=0
  shift
  "$horizon" "$@" >"$work/out" 2>&1 || status=$?
  [ "$status" -eq "$expected" ] || fail "horizon $* exited $status, expected $expected"
}

expect_line() {
  grep -qF -- "$1" "$work/out" || fail "no line containing: $1"
}
