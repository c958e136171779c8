#!/bin/sh
# Runs one headless otf-teleop session on the simulated rig and checks what it leaves: a
# JSON report with a trial outcome, a whole trial log, bird's-eye PNGs that are PNGs and a
# video that is an AVI.
# usage: teleop_session.sh OTF_TELEOP PYTHON WORK_DIR SLOW [OPTIONS...]
#   SLOW is 1 in a sanitizer build, where the simulated camera renders a frame in about
#   1.5 s: the camera is then always stale, the force never comes on, and "never ran" is the
#   session's true outcome.
set -eu
teleop=$1 python=$2 work=$3 slow=$4
shift 4
here=$(dirname "$0")
rm -rf "$work"
mkdir -p "$work"
status=0
"$teleop" --json --log "$work/trial.csv" --view "$work/view.png" --snapshots "$work" \
  --video "$work/session.avi" "$@" > "$work/report.json" || status=$?
# exit 1 for a session that never ran (checked below), 0 for a trial
[ $status -eq 0 ] || { [ "$slow" = 1 ] && [ $status -eq 1 ]; } || { echo "exit $status"; exit 1; }
# Whether the trial is valid depends on the simulated camera keeping up (a stale camera is
# a fault); teleop_check.py checks that an invalid one says why.
if [ "$slow" = 1 ]; then outcomes="bound escaped time-limit never-ran"; else outcomes="bound escaped time-limit"; fi
# shellcheck disable=SC2086 # the outcomes are words
"$python" "$here/teleop_check.py" "$work/report.json" "$work/trial.csv" --outcome $outcomes --min-rows 100
grep -q '"never ran"' "$work/report.json" || grep -q '"completion_time_s"' "$work/report.json" ||
  { echo "no trial measures"; cat "$work/report.json"; exit 1; }
for png in "$work/view.png" "$work/view-0000.png"; do
  [ "$(head -c 8 "$png" | od -An -tx1 | tr -d ' \n')" = "89504e470d0a1a0a" ] || { echo "$png is not a PNG"; exit 1; }
done
[ "$(head -c 4 "$work/session.avi")" = "RIFF" ] || { echo "session.avi is not an AVI"; exit 1; }
cat "$work/report.json"
