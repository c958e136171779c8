#!/usr/bin/env python3
"""Experiment III contact by contact, from `otf-sim experiment3 --trace F.csv`.

usage: contacts.py F.csv [--json]

A contact is a run of ticks of one attempt in which the trap is inside an obstacle
(trap_depth_um > 0: within the sum of the radii, as otforce/metrics.h counts contact).
It "ended by an escape" when the attempt's last tick is in it and the bead escaped there.
Per condition: contacts per trial, how many an escape ended, their durations and depths
(escaped and kept apart), the peak force sent per contact, the hand's speed in and out of
contact, and the share of contact ticks in which the bead rode more than 0.5 um above the
trap, the guidance was still ramping in (within 0.5 s of an engage), or the stage was
travel-clamped. The total contact per trial is otf-sim's steering_contact_s.
"""
import csv
import json
import math
import sys

TRAVEL_CLAMPED = 16  # otf_teleop_flag
TICK_S = 0.001


def mean_sd(xs):
    if not xs:
        return None, None
    m = sum(xs) / len(xs)
    sd = math.sqrt(sum((x - m) ** 2 for x in xs) / (len(xs) - 1)) if len(xs) > 1 else 0.0
    return m, sd


def attempts(path):
    """The trace's rows, one attempt (a list of rows) at a time."""
    with open(path, newline="") as f:
        rows, key = [], None
        for row in csv.DictReader(f):
            k = (row["condition"], row["seed"], row["sphere"], row["attempt"])
            if k != key and rows:
                yield rows
                rows = []
            key = k
            rows.append(row)
        if rows:
            yield rows


def summarise(path):
    conditions = {}
    for rows in attempts(path):
        c = conditions.setdefault(rows[0]["condition"], {"trials": set(), "contacts": [], "contact_s": 0.0,
                                                         "ticks": 0, "in": [0, 0.0], "out": [0, 0.0],
                                                         "lifted": 0, "ramping": 0, "clamped": 0})
        c["trials"].add(rows[0]["seed"])
        contact = None
        for i, row in enumerate(rows):
            # A tick's contact lasts until the next tick (otforce/metrics.h); the last tick of
            # an attempt lasts one period if the bead escaped there, else (the run's end) none.
            last = i + 1 == len(rows)
            escaped = last and row["event"] == "escaped"
            dt = float(rows[i + 1]["time_s"]) - float(row["time_s"]) if not last else TICK_S if escaped else 0.0
            depth = float(row["trap_depth_um"])
            speed = math.hypot(float(row["hand_vx_mm_s"]), float(row["hand_vy_mm_s"]))
            if depth <= 0:
                if contact is not None:
                    c["contacts"].append(contact)
                contact = None
                c["out"][0] += 1
                c["out"][1] += speed
                continue
            if contact is None:
                contact = {"duration_s": 0.0, "depth_um": 0.0, "force_N": 0.0, "escaped": False}
            contact["duration_s"] += dt
            contact["depth_um"] = max(contact["depth_um"], depth)
            force = math.sqrt(sum(float(row[f"force_{a}_N"]) ** 2 for a in "xyz"))
            contact["force_N"] = max(contact["force_N"], force)
            contact["escaped"] = escaped
            c["contact_s"] += dt
            c["ticks"] += 1
            c["in"][0] += 1
            c["in"][1] += speed
            c["lifted"] += float(row["bead_z_um"]) - float(row["trap_z_um"]) > 0.5
            c["ramping"] += float(row["since_engage_s"]) < 0.5
            c["clamped"] += (int(row["flags"]) & TRAVEL_CLAMPED) != 0
        if contact is not None:
            c["contacts"].append(contact)
    report = {}
    for name, c in conditions.items():
        trials = len(c["trials"])
        contacts = c["contacts"]
        escaped = [x for x in contacts if x["escaped"]]
        kept = [x for x in contacts if not x["escaped"]]
        ticks = max(c["ticks"], 1)

        def stat(xs, key):
            m, sd = mean_sd([x[key] for x in xs])
            return {"mean": m, "sd": sd, "count": len(xs)}

        report[name] = {
            "trials": trials,
            "contacts_per_trial": len(contacts) / trials,
            "contact_s_per_trial": c["contact_s"] / trials,
            "ended_by_escape": len(escaped) / max(len(contacts), 1),
            "duration_escaped_s": stat(escaped, "duration_s"),
            "duration_kept_s": stat(kept, "duration_s"),
            "depth_escaped_um": stat(escaped, "depth_um"),
            "depth_kept_um": stat(kept, "depth_um"),
            "peak_force_N": stat(contacts, "force_N"),
            "hand_speed_in_contact_mm_s": c["in"][1] / max(c["in"][0], 1),
            "hand_speed_outside_mm_s": c["out"][1] / max(c["out"][0], 1),
            "bead_lifted_share": c["lifted"] / ticks,
            "ramping_share": c["ramping"] / ticks,
            "travel_clamped_share": c["clamped"] / ticks,
        }
    return report


def cell(s, unit, digits=2):
    if s["mean"] is None:
        return "none"
    return f"{s['mean']:.{digits}g} ± {s['sd']:.2g} {unit}".strip()


def main(argv):
    if len(argv) < 2 or argv[1] in ("-h", "--help") or len(argv) > 3 or (len(argv) == 3 and argv[2] != "--json"):
        asked = len(argv) > 1 and argv[1] in ("-h", "--help")
        print(__doc__.strip(), file=sys.stdout if asked else sys.stderr)
        return 0 if asked else 2
    try:
        report = summarise(argv[1])
    except (OSError, KeyError, ValueError) as e:
        print(f"contacts.py: cannot read the trace '{argv[1]}': {e}", file=sys.stderr)
        return 3
    if len(argv) == 3:
        print(json.dumps(report))
        return 0
    names = sorted(report)
    lines = [("per contact", lambda r: ""),
             ("trials", lambda r: str(r["trials"])),
             ("contacts per trial", lambda r: f"{r['contacts_per_trial']:.1f}"),
             ("contact per trial", lambda r: f"{r['contact_s_per_trial']:.2f} s"),
             ("ended by an escape", lambda r: f"{100 * r['ended_by_escape']:.0f} %"),
             ("duration, ended by an escape", lambda r: cell(r["duration_escaped_s"], "s")),
             ("duration, bead kept", lambda r: cell(r["duration_kept_s"], "s")),
             ("depth, ended by an escape", lambda r: cell(r["depth_escaped_um"], "um")),
             ("depth, bead kept", lambda r: cell(r["depth_kept_um"], "um")),
             ("force sent, peak per contact", lambda r: cell(r["peak_force_N"], "N")),
             ("hand speed in contact (outside)",
              lambda r: f"{r['hand_speed_in_contact_mm_s']:.1f} ({r['hand_speed_outside_mm_s']:.1f}) mm/s"),
             ("bead > 0.5 um above the trap", lambda r: f"{100 * r['bead_lifted_share']:.0f} % of contact"),
             ("guidance ramping in (< 0.5 s)", lambda r: f"{100 * r['ramping_share']:.0f} % of contact"),
             ("stage travel-clamped", lambda r: f"{100 * r['travel_clamped_share']:.0f} % of contact")]
    print("| " + " | ".join(["per contact"] + names) + " |")
    print("|" + "---|" * (len(names) + 1))
    for label, f in lines[1:]:
        print("| " + " | ".join([label] + [f(report[n]) for n in names]) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
