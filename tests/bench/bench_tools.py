#!/usr/bin/env python3
"""Whole-process timings of the calibration tools, each beside a floor measured in the
same run (startup_baseline): one JSON object, medians of --repeats runs.

  calibrate_version_ms   otf-calibrate --version (target <= 30 ms)
  learn_version_ms       otf-learn --version
  baseline_load_ms       a program that loads libotforce and prints its version
  calibrate_psd_1e6_ms   otf-calibrate psd on a CSV of 10^6 samples, reading included
                         (target <= 150 ms)
  calibrate_psd_1e6_npy_ms  the same samples as a NumPy .npy file
  baseline_read_1e6_ms   the floor program reading the same file with strtod
  libraries_loaded       shared libraries otf-calibrate loads (ldd)

Each _ms figure has a _cpu_ms twin: the median CPU time (user + system) of the same
runs, which other programs on a shared machine disturb less than the wall clock.

usage: bench_tools.py --calibrate P --learn P --baseline P --work DIR [--repeats N]
"""
import argparse
import json
import math
import os
import random
import resource
import struct
import subprocess
import time


def median_ms(command, repeats):
    """Medians of the wall-clock and the CPU time of `repeats` runs, ms."""
    times, cpu = [], []
    for _ in range(repeats):
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        subprocess.run(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
        times.append(time.perf_counter() - t0)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu.append(after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime)
    times.sort()
    cpu.sort()
    return round(1e3 * times[len(times) // 2], 2), round(1e3 * cpu[len(cpu) // 2], 2)


def trace_npy(csv, path):
    """The CSV's samples as a little-endian float64 .npy (format version 1.0)."""
    if os.path.exists(path):
        return
    with open(csv) as f:
        f.readline()
        values = [float(line) for line in f]
    header = "{'descr': '<f8', 'fortran_order': False, 'shape': (%d,), }" % len(values)
    header += " " * (63 - (10 + len(header)) % 64) + "\n"
    with open(path, "wb") as f:
        f.write(b"\x93NUMPY\x01\x00" + struct.pack("<H", len(header)) + header.encode("latin-1"))
        f.write(struct.pack("<%dd" % len(values), *values))


def trace_csv(path, n):
    """10^6 point samples at 50 kHz of a 0.5 um bead at 100 pN/um (the exact AR(1))."""
    if os.path.exists(path):
        return
    rng = random.Random(1)
    c = math.exp(-2 * math.pi * 1686.0 / 50000.0)
    kick = 0.00636 * math.sqrt(1 - c * c)  # sigma = sqrt(D / (2 pi f_c)), D = kT / gamma
    x = 0.0
    with open(path, "w") as f:
        f.write("x_um\n")
        for _ in range(n):
            x = c * x + kick * rng.gauss(0.0, 1.0)
            f.write(f"{x:.6e}\n")


def main():
    parser = argparse.ArgumentParser()
    for name in ("calibrate", "learn", "baseline", "work"):
        parser.add_argument("--" + name, required=True)
    parser.add_argument("--repeats", type=int, default=21)
    args = parser.parse_args()
    os.makedirs(args.work, exist_ok=True)
    csv = os.path.join(args.work, "trace_1e6.csv")
    trace_csv(csv, 1_000_000)
    npy = os.path.join(args.work, "trace_1e6.npy")
    trace_npy(csv, npy)
    psd = [args.calibrate, "psd", csv, "--sample-rate-hz", "50000", "--radius-um", "0.5",
           "--temperature-c", "20", "--json"]
    libraries = subprocess.run(["ldd", args.calibrate], capture_output=True, text=True).stdout
    result = {"repeats": args.repeats}

    def timed(key, command, repeats):
        result[key], result[key.replace("_ms", "_cpu_ms")] = median_ms(command, repeats)

    timed("calibrate_version_ms", [args.calibrate, "--version"], args.repeats)
    result["calibrate_version_target_ms"] = 30
    timed("learn_version_ms", [args.learn, "--version"], args.repeats)
    timed("baseline_load_ms", [args.baseline], args.repeats)
    timed("calibrate_psd_1e6_ms", psd, max(3, args.repeats // 3))
    result["calibrate_psd_1e6_target_ms"] = 150
    timed("calibrate_psd_1e6_npy_ms", [args.calibrate, "psd", npy] + psd[3:], max(3, args.repeats // 3))
    timed("baseline_read_1e6_ms", [args.baseline, csv], max(3, args.repeats // 3))
    result["libraries_loaded"] = sum(1 for line in libraries.splitlines() if "=>" in line)
    print(json.dumps(result))


if __name__ == "__main__":
    main()
