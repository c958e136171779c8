#!/bin/sh
# Runs a command against a fresh otf-emu: starts the emulator on a pseudo-terminal, puts
# its link path wherever the command says @LINK@, runs the command, stops the emulator.
# usage: with_emu.sh OTF_EMU PROTOCOL "EMU OPTIONS" COMMAND [ARGS...]   ("-": no options)
set -u
emu=$1 protocol=$2 options=$3
[ "$options" = "-" ] && options=""
shift 3
link="${TMPDIR:-/tmp}/otf-tool-emu-$$"
# shellcheck disable=SC2086 # the options are words
"$emu" "$protocol" --link "$link" --lifetime-s 60 $options 2>/dev/null &
pid=$!
trap 'kill $pid 2>/dev/null; wait $pid 2>/dev/null; rm -f "$link"' EXIT
i=0
while [ ! -L "$link" ] && [ $i -lt 500 ]; do sleep 0.01; i=$((i + 1)); done
[ -L "$link" ] || { echo "with_emu.sh: otf-emu did not create $link"; exit 1; }
cmd=""
for arg in "$@"; do
  cmd="$cmd '$(printf '%s' "$arg" | sed "s|@LINK@|$link|g; s|'|'\\\\''|g")'"
done
eval "set -- $cmd"
"$@"
