#!/bin/sh
# Runs one headless otf-teleop session on the simulated rig and checks what it leaves: a
# JSON report with an outcome and the trial measures, a trial log with its header and a
# row per tick, bird's-eye PNGs that are PNGs and a video that is an AVI.
# usage: teleop_session.sh OTF_TELEOP WORK_DIR [OPTIONS...]
set -eu
teleop=$1 work=$2
shift 2
rm -rf "$work"
mkdir -p "$work"
"$teleop" --json --log "$work/trial.csv" --view "$work/view.png" --snapshots "$work" \
  --video "$work/session.avi" "$@" > "$work/report.json"
grep -Eq '"outcome": "(bound|escaped|time limit)"' "$work/report.json" || { [ "$(head -c 4 "$work/session.avi")" = "RIFF" ] || { echo "session.avi is not an AVI"; exit 1; }
cat "$work/report.json"; exit 1; }
grep -Eq '"completion_time_s": [0-9.]+, "steering_contact_s"' "$work/report.json" || { [ "$(head -c 4 "$work/session.avi")" = "RIFF" ] || { echo "session.avi is not an AVI"; exit 1; }
cat "$work/report.json"; exit 1; }
head -n 1 "$work/trial.csv" | grep -q '^t_s,stylus_x_mm,stylus_y_mm,stylus_z_mm,stage_x_um' || exit 1
rows=$(wc -l < "$work/trial.csv")
[ "$rows" -gt 100 ] || { echo "teleop_session.sh: only $rows log rows"; exit 1; }
for png in "$work/view.png" "$work/view-0000.png"; do
  [ "$(head -c 8 "$png" | od -An -tx1 | tr -d ' \n')" = "89504e470d0a1a0a" ] || { echo "$png is not a PNG"; exit 1; }
done
[ "$(head -c 4 "$work/session.avi")" = "RIFF" ] || { echo "session.avi is not an AVI"; exit 1; }
cat "$work/report.json"
