#!/usr/bin/env python3
"""The haptic loop under load: otf-teleop sessions on the simulated rig, each with the
machine as it is and with every core kept busy by spinning processes, each with and without
real-time priority (--no-realtime). One JSON object: for each case the loop's statistics
from the session report (ticks, lost periods, whether 1 kHz was kept, whether SCHED_FIFO was
granted, tick periods, the largest force step) and the load average while it ran.

Each session's task is a goal 2 um from where the default simulated specimen's trapped
sphere starts, with no anchor to bind to, so the session runs its whole --seconds (unless the
bead escapes) with the guidance acting. The busy processes are plain spin loops at normal priority,
one per core (--busy N to choose), started before the session and stopped after it.

usage: bench_haptic_load.py --teleop PATH [--seconds S] [--busy N] [--seed S]
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

# The default simulated specimen's trapped sphere starts at (12, 30, 1.925) um (otforce/sim.h).
GOAL_TASK = {"trapped_id": 0, "goal_um": [14.0, 30.0, 1.925]}

LOOP_KEYS = ("ticks", "lost_periods", "late_ticks", "rate_met", "realtime", "max_tick_gap_ms",
             "max_force_step_N", "step_limited_ticks", "faulted_ticks", "outcome")


def spin():
    """A process that keeps one core busy until it is killed."""
    return subprocess.Popen([sys.executable, "-c", "while True: pass"])


def session(teleop, task, seconds, seed, realtime, busy):
    spinners = [spin() for _ in range(busy)]
    try:
        command = [teleop, "--json", "--task", task, "--seed", str(seed), "--duration-s", str(seconds)]
        if not realtime:
            command.append("--no-realtime")
        done = subprocess.run(command, capture_output=True, text=True, timeout=seconds + 60)
        load_1min = os.getloadavg()[0]
    finally:
        for s in spinners:
            s.kill()
            s.wait()
    if done.returncode not in (0, 1):
        raise SystemExit(f"bench_haptic_load: otf-teleop exited {done.returncode}: {done.stderr.strip()}")
    report = json.loads(done.stdout)
    row = {k: report[k] for k in LOOP_KEYS}
    row.update({k: report["haptic"][k] for k in ("period_median_ms", "period_p99_ms", "period_max_ms",
                                                  "within_0_2_ms_share")})
    row["asked_realtime"] = realtime
    row["busy_processes"] = busy
    row["load_average_1min"] = load_1min
    return row


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--teleop", required=True)
    parser.add_argument("--seconds", type=float, default=10.0)
    parser.add_argument("--busy", type=int, default=os.cpu_count() or 2)
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    if not (0 < args.seconds <= 600) or args.busy < 0:
        parser.error("--seconds takes (0, 600] and --busy a count >= 0")
    cases = {}
    with tempfile.TemporaryDirectory(prefix="otf-haptic-load-") as work:
        task = os.path.join(work, "goal.json")
        with open(task, "w") as f:
            json.dump(GOAL_TASK, f)
        for busy_name, busy in (("idle", 0), ("busy", args.busy)):
            for rt_name, realtime in (("realtime", True), ("no_realtime", False)):
                cases[f"{busy_name}_{rt_name}"] = session(args.teleop, task, args.seconds, args.seed, realtime, busy)
    print(json.dumps({"benchmark": "haptic_load", "cores": os.cpu_count(), "seconds": args.seconds,
                      "cases": cases}))


if __name__ == "__main__":
    main()
