#!/usr/bin/env python3
"""Real frames from other groups (tests/data/real/README.md): otf-vision beside each
reference (manual counts, a published track, the reference method's own positions) and
beside trackpy with numba, on the same frames, with otf-vision's default profile fit and
without it (--refine radial). Times are CPU time of the thread doing the work:
otf-vision's detect_ms (the library call), time.thread_time() around trackpy.

The peers are installed into a virtual environment that this script creates (pip from
PyPI; compare_peers.py's). Prints one JSON object; --markdown also prints the README table.

usage: compare_real.py --vision PATH/otf-vision [--data DIR] [--venv DIR] [--markdown]
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from compare_peers import ensure_venv  # noqa: E402

# Manual counts of every bead, doublets and multiplets included, by five people
# (biopixR's survey: vignettes/detailed/data/comparison/*.csv, task 1).
MANUAL = {
    "beads_large1.png": [100, 102, 94, 101, 97],
    "beads_large2.png": [744, 762, 738, 725, 673],
    "beads_ch3.png": [424, 435, 397, 455, 386],
}


def ours(vision, args):
    out = subprocess.run([vision, *args, "--json"], check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


def nearest(points, x, y):
    import numpy as np
    if len(points) == 0:
        return None, float("inf")
    d = np.hypot(points[:, 0] - x, points[:, 1] - y)
    j = int(np.argmin(d))
    return j, float(d[j])


def compare_positions(a, b, within):
    """Pairs each point of a with its nearest in b within `within` px: matched count and
    the RMS difference per coordinate."""
    import numpy as np
    se, matched = [], 0
    for x, y in a:
        j, d = nearest(b, x, y)
        if j is not None and d < within:
            matched += 1
            se.append((b[j, 0] - x) ** 2 + (b[j, 1] - y) ** 2)
    return matched, (float(np.sqrt(np.mean(se) / 2)) if se else None)


def timed(function, *args, **kwargs):
    t0 = time.thread_time()
    result = function(*args, **kwargs)
    return result, 1000.0 * (time.thread_time() - t0)


def run(vision, data):
    import cv2
    import numpy as np
    import trackpy as tp
    tp.quiet()
    report = {}

    # Dark particles: trackpy's walkthrough (1 um latex in water), its settings: the green
    # channel, diameter 11, invert, minmass 20.
    rows = []
    for i in range(3):
        path = os.path.join(data, f"bulk_water_{i:03d}.png")
        o = ours(vision, ["detect", path])
        green = cv2.imread(path, cv2.IMREAD_UNCHANGED)[:, :, 1]
        tp.locate(green[:100, :100], 11, invert=True, minmass=20)  # numba compiles, untimed
        f, ms = timed(tp.locate, green, 11, invert=True, minmass=20)
        a = np.array([[s["x_px"], s["y_px"]] for s in o["spheres"]]).reshape(-1, 2)
        b = f[["x", "y"]].to_numpy()
        matched, rms = compare_positions(a, b, 3.0)
        fast = ours(vision, ["detect", path, "--refine", "radial"])
        c = np.array([[s["x_px"], s["y_px"]] for s in fast["spheres"]]).reshape(-1, 2)
        fast_matched, fast_rms = compare_positions(c, b, 3.0)
        rows.append({"ours": len(a), "trackpy": len(b), "matched": matched, "rms_px": rms,
                     "ours_ms": o["detect_ms"], "trackpy_ms": ms,
                     "models": sorted({s["model"] for s in o["spheres"]}),
                     "ours_radial": {"count": len(c), "matched": fast_matched, "rms_px": fast_rms,
                                     "ms": fast["detect_ms"]}})
    report["bulk_water"] = rows

    # Bright-field rings: trackpy's brightfield example (Rinaldin et al., Soft Matter 2019),
    # its settings: locate with diameter 9, minmass 300, refined by locate_brightfield_ring
    # with diameter 15.
    rows = []
    for i in range(3):
        path = os.path.join(data, f"brightfield_{i:04d}.png")
        o = ours(vision, ["detect", path])
        image = cv2.imread(path, cv2.IMREAD_UNCHANGED)
        def reference(im):
            first = tp.locate(im, 9, minmass=300)
            return tp.locate_brightfield_ring(im, 15, previous_coords=first)
        reference(image)  # compile, untimed
        f, ms = timed(reference, image)
        a = np.array([[s["x_px"], s["y_px"]] for s in o["spheres"]]).reshape(-1, 2)
        b = f[["x", "y"]].to_numpy()
        matched, rms = compare_positions(a, b, 3.0)
        rows.append({"ours": len(a), "trackpy": len(b), "matched": matched, "rms_px": rms,
                     "ours_ms": o["detect_ms"], "trackpy_ms": ms,
                     "ours_r_px": [round(s["r_px"], 2) for s in o["spheres"]],
                     "trackpy_r_px": [round(float(r), 2) for r in f["r"]] if "r" in f else None})
    report["brightfield"] = rows

    # Fluorescent microbeads with manual counts: ours with the defaults (and, for the
    # smallest beads, --min-radius-px 1.5); trackpy locate with a diameter covering the
    # beads and no minmass (its defaults), and with minmass at a tenth of the median mass.
    rows = {}
    for name, counts in MANUAL.items():
        path = os.path.join(data, name)
        entry = {"manual_mean": float(np.mean(counts)), "manual_sd": float(np.std(counts, ddof=1))}
        for label, extra in (("defaults", []), ("min_radius_1.5", ["--min-radius-px", "1.5"]),
                             ("radial", ["--refine", "radial"])):
            o = ours(vision, ["detect", path, *extra])
            kinds = [s["kind"] for s in o["spheres"]]
            entry["ours_" + label] = {"count": len(kinds), "bright_class": kinds.count("anchor"),
                                      "dim_class": kinds.count("mobile"), "ms": o["detect_ms"]}
        image = cv2.imread(path, cv2.IMREAD_UNCHANGED)
        diameter = 5 if name == "beads_ch3.png" else 13
        tp.locate(image[:100, :100], diameter)
        f, ms = timed(tp.locate, image, diameter)
        entry["trackpy_defaults"] = {"count": len(f), "ms": ms, "diameter": diameter}
        minmass = 0.1 * float(np.median(f["mass"])) if len(f) else 0.0
        g, ms = timed(tp.locate, image, diameter, minmass=minmass)
        entry["trackpy_minmass"] = {"count": len(g), "ms": ms, "minmass": minmass}
        rows[name] = entry
    report["beads"] = rows

    # A trapped bead in bright field (a bacterium on a bead, 40 frames of a 401-frame movie)
    # against the published track (Bead_Tracker, MATLAB: 1-based pixel coordinates).
    stack = os.path.join(data, "trapped_bead_40.tif")
    reference = np.loadtxt(os.path.join(data, "trapped_bead_track.tsv"), skiprows=1)[:, 1:3] - 1.0
    track = ours(vision, ["track", stack])
    pages = [cv2.imreadmulti(stack, flags=cv2.IMREAD_UNCHANGED)[1]][0]
    diffs, extra, found = [], 0, 0
    for k, ref in enumerate(reference):
        here = np.array([[t["x_px"], t["y_px"]] for t in track["tracks"] if t["frame"] == k and t["detected"]])
        j, d = nearest(here.reshape(-1, 2), ref[0], ref[1])
        if j is not None and d < 5.0:
            found += 1
            diffs.append(here[j] - ref)
        extra += max(0, len(here) - (1 if j is not None and d < 5.0 else 0))
    diffs = np.array(diffs)
    tp_diffs, tp_ms = [], 0.0
    tp.locate(pages[0], 41, invert=True)
    for k, ref in enumerate(reference):
        f, ms = timed(tp.locate, pages[k], 41, invert=True)
        tp_ms += ms
        j, d = nearest(f[["x", "y"]].to_numpy(), ref[0], ref[1])
        if j is not None and d < 5.0:
            tp_diffs.append(f[["x", "y"]].to_numpy()[j] - ref)
    tp_diffs = np.array(tp_diffs)

    def summary(d):
        if len(d) == 0:
            return {"found": 0}
        offset = d.mean(axis=0)
        return {"found": len(d), "rms_px": float(np.sqrt(np.mean(d ** 2))),
                "mean_offset_px": [float(offset[0]), float(offset[1])],
                "rms_about_offset_px": float(np.sqrt(np.mean((d - offset) ** 2)))}
    report["trapped_bead"] = {"frames": len(reference), "ours": {**summary(diffs), "extra_detections": extra,
                                                                 "ms": track["detect_ms_per_frame"]},
                              "trackpy_locate_41_invert": {**summary(tp_diffs), "ms": tp_ms / len(reference)}}
    return report


def markdown(report):
    f = lambda v, d=2: "-" if v is None else f"{v:.{d}f}"
    lines = ["| data (source) | reference | otf-vision | trackpy | centre RMS vs reference (px) | ms/frame otf-vision / trackpy |",
             "|---|---|---|---|---|---|"]
    for i, r in enumerate(report["bulk_water"]):
        lines.append(f"| bulk_water {i} (trackpy-examples) | trackpy walkthrough: {r['trackpy']} features | "
                     f"{r['ours']} ({', '.join(r['models'])}), {r['matched']} matched | (is the reference) | "
                     f"{f(r['rms_px'], 3)} | {f(r['ours_ms'], 1)} / {f(r['trackpy_ms'], 1)} |")
    for i, r in enumerate(report["brightfield"]):
        lines.append(f"| brightfield {i} (trackpy-examples) | locate_brightfield_ring: {r['trackpy']} | {r['ours']}, "
                     f"{r['matched']} matched | (is the reference) | {f(r['rms_px'], 3)} | "
                     f"{f(r['ours_ms'], 1)} / {f(r['trackpy_ms'], 1)} |")
    for name, e in report["beads"].items():
        d, m = e["ours_defaults"], e["ours_min_radius_1.5"]
        lines.append(f"| {name} (biopixR) | manual {e['manual_mean']:.1f} ± {e['manual_sd']:.1f} | "
                     f"{d['count']} (bright class {d['bright_class']}); --min-radius-px 1.5: {m['count']} "
                     f"(bright {m['bright_class']}) | {e['trackpy_defaults']['count']} (defaults), "
                     f"{e['trackpy_minmass']['count']} (minmass) | - | {f(d['ms'], 1)} / "
                     f"{f(e['trackpy_defaults']['ms'], 1)} |")
    t = report["trapped_bead"]
    o, p = t["ours"], t["trackpy_locate_41_invert"]
    lines.append(f"| trapped bead, {t['frames']} frames (Bead_Tracker) | published track | found {o['found']}, "
                 f"{o['extra_detections']} extra | found {p['found']} | {f(o.get('rms_px'), 2)} "
                 f"(about the mean offset {f(o.get('rms_about_offset_px'), 2)}); trackpy "
                 f"{f(p.get('rms_px'), 2)} ({f(p.get('rms_about_offset_px'), 2)}) | "
                 f"{f(o['ms'], 1)} / {f(p['ms'], 1)} |")
    lines += ["", "| crowded frame | otf-vision --refine radial | ms/frame: --refine radial / profile (default) / trackpy |",
              "|---|---|---|"]
    for i, r in enumerate(report["bulk_water"]):
        q = r["ours_radial"]
        lines.append(f"| bulk_water {i} | {q['count']}, {q['matched']} within 3 px of trackpy's, RMS "
                     f"{f(q['rms_px'], 3)} px | {f(q['ms'], 1)} / {f(r['ours_ms'], 1)} / {f(r['trackpy_ms'], 1)} |")
    for name, e in report["beads"].items():
        q = e["ours_radial"]
        lines.append(f"| {name} | {q['count']} (bright class {q['bright_class']}; manual {e['manual_mean']:.1f}) | "
                     f"{f(q['ms'], 1)} / {f(e['ours_defaults']['ms'], 1)} / {f(e['trackpy_defaults']['ms'], 1)} |")
    return "\n".join(lines)


def speed(report):
    """Per crowded frame, otf-vision's time over trackpy's, with and without the fit."""
    rows = [(f"bulk_water {i}", r["ours_ms"], r["ours_radial"]["ms"], r["trackpy_ms"])
            for i, r in enumerate(report["bulk_water"])]
    rows += [(name, e["ours_defaults"]["ms"], e["ours_radial"]["ms"], e["trackpy_defaults"]["ms"])
             for name, e in report["beads"].items()]
    return {name: {"profile_over_trackpy": profile / peer, "radial_over_trackpy": radial / peer}
            for name, profile, radial, peer in rows}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--vision", required=True, help="path to otf-vision")
    parser.add_argument("--data", default=os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                                       "..", "data", "real"))
    parser.add_argument("--venv", default=os.path.join(tempfile.gettempdir(), "otforce-peers"))
    parser.add_argument("--markdown", action="store_true")
    args = parser.parse_args()
    ensure_venv(os.path.abspath(args.venv))
    report = run(os.path.abspath(args.vision), os.path.abspath(args.data))
    report["speed_on_crowded_frames"] = speed(report)
    slower = [name for name, r in report["speed_on_crowded_frames"].items() if r["radial_over_trackpy"] > 1.0]
    if slower:
        print(f"compare_real.py: --refine radial was slower than trackpy on {', '.join(slower)}", file=sys.stderr)
    print(json.dumps(report, indent=1))
    if args.markdown:
        print()
        print(markdown(report))


if __name__ == "__main__":
    main()
