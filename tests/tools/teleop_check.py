#!/usr/bin/env python3
"""Checks what an otf-teleop session left: the JSON report (its outcome, validity and
device) and the trial log (the header, every row whole and numeric, ticks in order).

usage: teleop_check.py REPORT.json TRIAL.csv [--outcome O ...] [--valid yes|no]
                       [--device NAME] [--min-rows N] [--last-flags BITS]
Exit 0 when every check holds; otherwise the first failure on stderr and exit 1.
"""
import argparse
import csv
import json
import math
import sys

HEADER = ("t_s,stylus_x_mm,stylus_y_mm,stylus_z_mm,stage_x_um,stage_y_um,stage_z_um,"
          "trapped_x_um,trapped_y_um,trapped_z_um,bead_x_um,bead_y_um,bead_z_um,"
          "force_x_N,force_y_N,force_z_N,field_x_N,field_y_N,field_z_N,"
          "fixture_x_N,fixture_y_N,fixture_z_N,drag_x_N,drag_y_N,drag_z_N,flags,lost_periods,event").split(",")


def fail(message):
    print(f"teleop_check: {message}", file=sys.stderr)
    sys.exit(1)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("report")
    p.add_argument("log")
    p.add_argument("--outcome", nargs="+", help="the outcomes allowed; - stands for a space")
    p.add_argument("--valid", choices=["yes", "no"])
    p.add_argument("--device")
    p.add_argument("--min-rows", type=int, default=1)
    p.add_argument("--last-flags", type=int, default=0, help="bits the last row must have")
    a = p.parse_args()
    with open(a.report) as f:
        report = json.load(f)
    if a.outcome and report["outcome"] not in [o.replace("-", " ") for o in a.outcome]:
        fail(f"outcome is {report['outcome']!r}, not one of {a.outcome}")
    if a.valid and report["valid"] != (a.valid == "yes"):
        fail(f"valid is {report['valid']} ({report['invalid_reasons']})")
    if a.device and report["device"] != a.device:
        fail(f"device is {report['device']!r}, not {a.device!r}")
    if not report["valid"] and not report["invalid_reasons"]:
        fail("an invalid trial without a reason")
    if report["outcome"] in ("bound", "escaped") and "measures" in report and \
            report["measures"]["valid"] != report["valid"]:
        fail("the measures' validity differs from the trial's")
    with open(a.log, newline="") as f:
        rows = list(csv.reader(f))
    if rows[0] != HEADER:
        fail(f"the log's header is {rows[0]}")
    body = rows[1:]
    if len(body) < a.min_rows:
        fail(f"only {len(body)} log rows")
    previous = -math.inf
    for k, row in enumerate(body, start=2):
        if len(row) != len(HEADER):
            fail(f"log line {k} has {len(row)} fields, not {len(HEADER)}")
        values = [float(v) for v in row[:-1]]
        if not all(math.isfinite(v) for v in values):
            fail(f"log line {k} holds a non-finite number")
        if values[0] <= previous:
            fail(f"log line {k}: time {values[0]} does not follow {previous}")
        previous = values[0]
        force = math.sqrt(sum(v * v for v in values[13:16]))
        if force > 2.0 + 1e-9:
            fail(f"log line {k}: |F| = {force} N above the cap")
    if int(body[-1][25]) & a.last_flags != a.last_flags:
        fail(f"the last row's flags {body[-1][25]} lack {a.last_flags}")
    if report["log_rows"] != len(body) + report["log_rows_dropped"]:
        fail(f"the report counts {report['log_rows']} rows, the log has {len(body)}")
    print(f"teleop_check: {report['outcome']}, valid {report['valid']}, {len(body)} log rows")


if __name__ == "__main__":
    main()
