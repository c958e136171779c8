#!/bin/sh
# Runs a command and checks its exit code and output, the way a script calling our tools
# would depend on them.
# usage: expect.sh EXIT_CODE PATTERN COMMAND [ARGS...]
#   PATTERN is an extended regular expression that stdout and stderr together must match.
#   A failing command (EXIT_CODE != 0) must print nothing on stdout: no number a script
#   could mistake for a result.
set -u
expected=$1 pattern=$2
shift 2
command_line="$*"
out=$(mktemp) err=$(mktemp)
trap 'rm -f "$out" "$err"' EXIT
"$@" > "$out" 2> "$err"
code=$?
fail() {
  echo "expect.sh: $*"; echo "command: $command_line"; echo "--- stdout"; cat "$out"; echo "--- stderr"; cat "$err"
  exit 1
}
[ "$code" -eq "$expected" ] || fail "exit code $code, expected $expected"
cat "$out" "$err" | grep -Eq -- "$pattern" || fail "output does not match /$pattern/"
if [ "$expected" -ne 0 ] && [ -s "$out" ]; then fail "a failing command printed on stdout"; fi
cat "$out"
exit 0
