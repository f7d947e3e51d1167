#!/bin/sh
# expect.sh CODE PATTERN COMMAND...
# Runs COMMAND and checks its exit status is CODE. On success (CODE 0) stdout must contain
# PATTERN (a grep -E pattern). On failure stdout must be empty and stderr exactly one line
# containing PATTERN.
code=$1; pattern=$2; shift 2
out=$(mktemp); err=$(mktemp)
trap 'rm -f "$out" "$err"' EXIT
"$@" >"$out" 2>"$err" </dev/null
rc=$?
fail() { echo "FAIL: $*"; echo "--- stdout"; head -c 2000 "$out"; echo "--- stderr"; cat "$err"; exit 1; }
[ "$rc" -eq "$code" ] || fail "exit status $rc, expected $code: $*"
if [ "$code" -eq 0 ]; then
    grep -Eq -- "$pattern" "$out" || fail "stdout lacks /$pattern/"
else
    [ -s "$out" ] && fail "stdout is not empty"
    [ "$(wc -l <"$err")" -eq 1 ] || fail "stderr is not one line"
    grep -Eq -- "$pattern" "$err" || fail "stderr lacks /$pattern/"
fi
echo "ok: $*"
