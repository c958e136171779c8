#!/bin/sh
# A signal 2 s into a session: the log is on disk and whole, the report says
# "interrupted" and not valid, and the exit code is 128 + the signal.
# The task steers to a goal without an anchor, so nothing ends the session before the signal.
# usage: teleop_signal.sh OTF_TELEOP PYTHON WORK_DIR SIGNAL EXPECTED_EXIT TASK.json
set -u
teleop=$1 python=$2 work=$3 signal=$4 expected=$5 task=$6
here=$(dirname "$0")
rm -rf "$work"
mkdir -p "$work"
"$teleop" --json --duration-s 30 --task "$task" --log "$work/trial.csv" > "$work/report.json" 2> "$work/stderr.txt" &
pid=$!
# 2 s into the session: from its first logged tick (the set-up takes a while under load).
i=0
while [ "$( (wc -l < "$work/trial.csv") 2>/dev/null || echo 0)" -lt 2 ] && [ $i -lt 600 ]; do sleep 0.05; i=$((i + 1)); done
sleep 2
kill -s "$signal" $pid
wait $pid
status=$?
[ $status -eq "$expected" ] || { echo "exit $status, not $expected"; cat "$work/stderr.txt"; exit 1; }
# "never ran" when the simulated camera was too slow for the session ever to engage (the
# force stays off while the camera is stale): that is the true outcome then.
"$python" "$here/teleop_check.py" "$work/report.json" "$work/trial.csv" --outcome interrupted "never ran" --valid no \
  --min-rows 100 --last-flags 512
