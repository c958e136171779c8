#!/bin/sh
# The stage goes away mid-session (otf-emu closes its terminal after 14 commands, a few
# after the session's first moves: the stage is sent a command only when it must move): exit 1,
# the report names the stage, the trial is not valid, and the log holds every tick up to
# the fault, the last one with zero force and the finished flag.
# usage: teleop_stage_fault.sh OTF_TELEOP OTF_EMU PYTHON WORK_DIR
set -u
teleop=$1 emu=$2 python=$3 work=$4
here=$(dirname "$0")
rm -rf "$work"
mkdir -p "$work"
sh "$here/with_emu.sh" "$emu" pi-gcs "--disconnect-after 14" "$teleop" --stage "pi-gcs://@LINK@" \
  --duration-s 20 --json --log "$work/trial.csv" > "$work/report.json" 2> "$work/stderr.txt"
status=$?
[ $status -eq 1 ] || { echo "exit $status, not 1"; cat "$work/stderr.txt"; exit 1; }
grep -q "device failure: stage" "$work/stderr.txt" || { echo "stderr does not name the stage:"; cat "$work/stderr.txt"; exit 1; }
"$python" "$here/teleop_check.py" "$work/report.json" "$work/trial.csv" --outcome "device failure" --valid no \
  --device stage --min-rows 10 --last-flags 512
tail -n 1 "$work/trial.csv" | awk -F, '$14 != 0 || $15 != 0 || $16 != 0 { print "force after the fault: " $0; exit 1 }'
