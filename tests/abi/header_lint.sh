#!/bin/sh
# The flat C surface stays easy to bind (common.h "Types"): no long, bool, varargs, unions
# or callbacks in the public headers, and no #define constants - only include guards, the
# OTF_API export macro and the generated OTF_VERSION_* macros.
# usage: header_lint.sh INCLUDE_DIR GENERATED_INCLUDE_DIR
set -u
status=0
for header in "$1"/otforce/*.h "$2"/otforce/*.h; do
  code=$(sed 's:/\*.*\*/::g' "$header" | sed '/\/\*/,/\*\//d')
  for pattern in '\blong\b' '\bbool\b' '_Bool' '\.\.\.' '\bunion\b' '\(\*[a-z_]*\)[[:space:]]*\(' \
                 '\bunsigned\b' '\bshort\b'; do
    printf '%s\n' "$code" | grep -qE "$pattern"
    found=$?
    [ $found -le 1 ] || { echo "header_lint.sh: bad pattern $pattern"; exit 2; }
    if [ $found -eq 0 ]; then
      printf '%s: forbidden construct matching %s:\n' "$header" "$pattern"
      printf '%s\n' "$code" | grep -nE "$pattern"; status=1
    fi
  done
  defines=$(printf '%s\n' "$code" | grep -E '^[[:space:]]*#[[:space:]]*define' |
    grep -vE 'define[[:space:]]+(OTFORCE_[A-Z_]+_H|OTF_API|OTF_VERSION_[A-Z_]+)\b' || true)
  if [ -n "$defines" ]; then
    echo "$header: constants must be enum members, not macros:"; echo "$defines"; status=1
  fi
done
[ $status -eq 0 ] && echo "header_lint.sh: public headers follow the type rules"
exit $status
