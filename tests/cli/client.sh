#!/usr/bin/env bash
# The `horizon` client commands without a daemon (their runs against a fake
# horizond are tests/tools/client_*_test.cpp): nothing listening is one line
# naming the address and how to start horizond, exit 1; $HORIZON_URL is where
# they look, --url wins over it; a malformed address or an unreadable token
# file is refused before any request.
#   usage: client.sh HORIZON_BINARY SOURCE_DIR
set -euo pipefail
# shellcheck disable=SC2034 # used by lib/run.bash
horizon=${1:?usage: client.sh HORIZON_BINARY SOURCE_DIR}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# shellcheck source=lib/run.bash
source "$(dirname "$0")/lib/run.bash"

# A port nothing listens on: port 1 (tcpmux) is never served on a build machine.
unset HORIZON_URL HORIZON_TOKEN_FILE

echo "nothing listening: one line, the address, how to start horizond"
run 1 status --url http://127.0.0.1:1
expect_line "horizond is not running at http://127.0.0.1:1"
expect_line "horizond --config RIG.json"
[ "$(wc -l <"$work/out")" -eq 1 ] || fail "expected one line"

echo "HORIZON_URL is where the commands look; --url wins over it"
HORIZON_URL=http://127.0.0.1:2 run 1 capture --yes --name small-objects
expect_line "not running at http://127.0.0.1:2"
HORIZON_URL=http://127.0.0.1:2 run 1 sessions --url http://127.0.0.1:1
expect_line "not running at http://127.0.0.1:1"

echo "a malformed address and an unreadable token file are refused"
run 1 status --url 127.0.0.1:8470
expect_line "--url '127.0.0.1:8470' is not a daemon address"
HORIZON_TOKEN_FILE=$work/missing run 1 cancel --url http://127.0.0.1:1
expect_line "cannot read the token file $work/missing"

echo "resume needs the session's id"
run 2 resume
echo "client commands behave"
