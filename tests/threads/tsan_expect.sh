#!/bin/sh
# Runs a program built with ThreadSanitizer and checks what TSan said: the exit code (TSan's
# is 66 after any report), then each pattern, an extended regular expression that some line
# of the output (stdout and stderr) must match, or, written !PATTERN, that no line may match.
# usage: tsan_expect.sh EXIT_CODE PATTERN... -- COMMAND [ARGS...]
set -u
expected=$1
shift
patterns=$(mktemp) out=$(mktemp)
trap 'rm -f "$patterns" "$out"' EXIT
while [ $# -gt 0 ] && [ "$1" != "--" ]; do
  printf '%s\n' "$1" >> "$patterns"
  shift
done
[ $# -ge 2 ] || { echo "usage: tsan_expect.sh EXIT_CODE PATTERN... -- COMMAND [ARGS...]"; exit 2; }
shift
command_line="$*"
"$@" > "$out" 2>&1
code=$?
fail() {
  echo "tsan_expect.sh: $*"; echo "command: $command_line"; echo "TSAN_OPTIONS=${TSAN_OPTIONS:-}"
  echo "--- output"; cat "$out"
  exit 1
}
[ "$code" -eq "$expected" ] || fail "exit code $code, expected $expected"
while IFS= read -r pattern; do
  case $pattern in
    !*) ! grep -Eq -- "${pattern#!}" "$out" || fail "a line matches /${pattern#!}/" ;;
    *) grep -Eq -- "$pattern" "$out" || fail "no line matches /$pattern/" ;;
  esac
done < "$patterns"
cat "$out"
