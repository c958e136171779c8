#!/usr/bin/env python3
"""otforce's power-spectrum calibration beside pylake's (and tweezepy's) on the same traces.

1. The C-Trap photodiode trace that pylake ships as its reference (tests/data/real/):
   pylake's PassiveCalibrationModel (4.4 um bead, 20 C, 0.001002 Pa s, 100-23000 Hz, the
   photodiode's filter fitted) against `otf-calibrate psd --units V --detector diode`.
2. tweezepy's example bead trajectory (400 Hz, nm, camera blur), where tweezepy is installed.
3. Speed: pylake's in-process fit (spectrum + fit) of 10^6 samples against libotforce's
   (through the Python binding, in the same process), medians of --repeats runs.

The peers are installed into a virtual environment this script creates (pip from the
package registry); the test suite runs it only where that environment exists.
usage: compare_pylake.py --calibrate PATH/otf-calibrate --library PATH/libotforce.so
                         [--venv DIR] [--repeats N] [--markdown] [--install]
Prints one JSON object (and, with --markdown, the README's tables).
"""
import argparse
import json
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
REAL = os.path.join(REPO, "tests", "data", "real", "pylake_reference_trace.npz")
# tweezepy imports numba without declaring it.
PEERS = ["lumicks.pylake==1.8.0", "tweezepy==1.2.7", "numba", "emcee", "corner"]


def ensure_venv(venv, install):
    """Runs this script inside `venv`; creates it and installs the peers with --install."""
    python = os.path.join(venv, "bin", "python")
    if os.path.realpath(sys.prefix) == os.path.realpath(venv):
        return
    if not os.path.exists(python):
        if not install:
            print(f"compare_pylake.py: no {venv}; run with --install to make it", file=sys.stderr)
            sys.exit(77)  # ctest's skip code
        subprocess.run([sys.executable, "-m", "venv", venv], check=True)
    if install:
        subprocess.run([python, "-m", "pip", "install", "-q", *PEERS], check=True)
    os.execv(python, [python, *sys.argv])


def ours(calibrate, source, *options):
    run = subprocess.run([calibrate, "psd", source, *options, "--json"], capture_output=True, text=True)
    if run.returncode != 0:
        raise SystemExit(f"otf-calibrate failed ({run.returncode}): {run.stderr}")
    return json.loads(run.stdout)


def ctrap(calibrate):
    import numpy as np
    from lumicks.pylake.force_calibration import power_spectrum_calibration as psc
    from lumicks.pylake.force_calibration.calibration_models import PassiveCalibrationModel

    x = np.load(REAL)["arr_0"]
    model = PassiveCalibrationModel(4.4, temperature=20, viscosity=0.001002)
    ps = psc.calculate_power_spectrum(x, sample_rate=78125, num_points_per_block=100,
                                      fit_range=(100.0, 23000.0))
    fit = psc.fit_power_spectrum(power_spectrum=ps, model=model, bias_correction=False)
    theirs = {k: fit[k].value for k in ("kappa", "err_kappa", "fc", "err_fc", "D", "err_D", "Rd",
                                         "err_Rd", "Rf", "f_diode", "err_f_diode", "alpha",
                                         "err_alpha", "chi_squared_per_deg", "backing")}
    theirs["kappa"] *= 1e3  # pN/nm -> pN/um
    theirs["err_kappa"] *= 1e3
    mine = ours(calibrate, REAL + ":arr_0", "--sample-rate-hz", "78125", "--radius-um", "2.2",
                "--temperature-c", "20", "--viscosity-pa-s", "0.001002", "--units", "V",
                "--detector", "diode", "--fit-min-hz", "100", "--fit-max-hz", "23000")
    return theirs, mine


def tweezepy_example(calibrate):
    try:
        import tweezepy
    except ImportError:
        return None
    import numpy as np
    import tempfile
    trace = tweezepy.load_trajectory()
    psd = tweezepy.PSD(trace, fsample=400)
    psd.mlefit()
    res = psd.results
    kT = 4.1  # pN nm, tweezepy's default
    theirs = {"fc": res["k"] / (2 * np.pi * res["g"]), "D_um2_s": kT / res["g"] * 1e-6,
              "k_pN_um": res["k"] * 1e3, "redchi2": res["redchi2"]}
    with tempfile.NamedTemporaryFile("w", suffix=".csv", delete=False) as f:
        f.write("x_nm\n")
        np.savetxt(f, trace)
    try:
        mine = ours(calibrate, f.name, "--units", "nm", "--sample-rate-hz", "400", "--radius-um", "0.5",
                    "--temperature-c", "23.85", "--camera-exposure-s", "0.0025",
                    "--noise-floor", "none")  # tweezepy's model has no floor: like with like
    finally:
        os.unlink(f.name)
    return theirs, mine


def median_ms(fn, repeats):
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    times.sort()
    return 1e3 * times[len(times) // 2]


def speed(library, repeats):
    import numpy as np
    from lumicks.pylake.force_calibration import power_spectrum_calibration as psc
    from lumicks.pylake.force_calibration.calibration_models import PassiveCalibrationModel
    os.environ["OTFORCE_LIBRARY"] = library
    sys.path.insert(0, os.path.join(REPO, "bindings", "python"))
    from otforce import calibration

    # 10^6 samples at 50 kHz of a 0.5 um bead at 100 pN/um (f_c 1686 Hz), as bench_calibration.
    rng = np.random.default_rng(1)
    fs, n, fc = 50000.0, 1_000_000, 1686.0
    c = np.exp(-2 * np.pi * fc / fs)
    noise = rng.standard_normal(n) * np.sqrt(1 - c * c) * 0.00636  # sigma = sqrt(D / (2 pi f_c))
    x = np.empty(n)
    pos = 0.0
    for i in range(n):  # the exact AR(1) recursion
        pos = c * pos + noise[i]
        x[i] = pos
    model = PassiveCalibrationModel(1.0, temperature=20, viscosity=0.0010016, fast_sensor=True)

    def pylake_fit():
        ps = psc.calculate_power_spectrum(x, sample_rate=fs, num_points_per_block=100,
                                          fit_range=(10.0, 23000.0))
        psc.fit_power_spectrum(power_spectrum=ps, model=model)

    def pylake_diode():
        ps = psc.calculate_power_spectrum(x, sample_rate=fs, num_points_per_block=100,
                                          fit_range=(10.0, 23000.0))
        psc.fit_power_spectrum(power_spectrum=ps,
                               model=PassiveCalibrationModel(1.0, temperature=20, viscosity=0.0010016))

    def ours_fit():
        calibration.psd_calibrate(x, sample_rate_hz=fs, radius_um=0.5, temperature_c=20.0, fit_max_hz=23000.0)

    def ours_diode():
        calibration.psd_calibrate(x, sample_rate_hz=fs, radius_um=0.5, temperature_c=20.0, fit_max_hz=23000.0,
                                  detector=1)

    def variance():  # the memory-bound floor, as bench_calibration's baseline
        float(np.var(x))

    return {"samples": n, "repeats": repeats,
            "pylake_fit_ms": median_ms(pylake_fit, repeats),
            "pylake_diode_fit_ms": median_ms(pylake_diode, repeats),
            "otforce_fit_ms": median_ms(ours_fit, repeats),
            "otforce_diode_fit_ms": median_ms(ours_diode, repeats),
            "baseline_numpy_variance_ms": median_ms(variance, repeats)}


def markdown(result):
    t, m = result["ctrap"]
    rows = [("stiffness (pN/um)", t["kappa"], t["err_kappa"], m["stiffness_pN_per_um"], m["stiffness_err_pN_per_um"]),
            ("corner frequency (Hz)", t["fc"], t["err_fc"], m["corner_frequency_hz"], m["corner_frequency_err_hz"]),
            ("D (V^2/s)", t["D"], t["err_D"], m["diffusion_V2_per_s"], m["diffusion_err_V2_per_s"]),
            ("Rd (um/V)", t["Rd"], t["err_Rd"], m["displacement_sensitivity_um_per_V"], m["displacement_sensitivity_err_um_per_V"]),
            ("Rf (pN/V)", t["Rf"], None, m["force_sensitivity_pN_per_V"], m["force_sensitivity_err_pN_per_V"]),
            ("f_diode (Hz)", t["f_diode"], t["err_f_diode"], m["diode_frequency_hz"], m["diode_frequency_err_hz"]),
            ("alpha", t["alpha"], t["err_alpha"], m["diode_alpha"], m["diode_alpha_err"]),
            ("chi^2 per dof", t["chi_squared_per_deg"], None, m["chi2_per_dof"], None),
            ("backing (%)", t["backing"], None, m["backing_percent"], None)]
    print("| C-Trap trace | pylake 1.8.0 | otforce |\n|---|---|---|")
    for name, a, ae, b, be in rows:
        fa = f"{a:.4g}" + (f" ± {ae:.2g}" if ae is not None else "")
        fb = f"{b:.4g}" + (f" ± {be:.2g}" if be is not None else "")
        print(f"| {name} | {fa} | {fb} |")
    if result.get("tweezepy"):
        t, m = result["tweezepy"]
        print("\n| tweezepy example | tweezepy 1.2.7 | otforce |\n|---|---|---|")
        print(f"| corner frequency (Hz) | {t['fc']:.4g} | {m['corner_frequency_hz']:.4g} ± {m['corner_frequency_err_hz']:.2g} |")
        print(f"| D (um^2/s) | {t['D_um2_s']:.4g} | {m['diffusion_um2_per_s']:.4g} ± {m['diffusion_err_um2_per_s']:.2g} |")
        print(f"| reduced chi^2 | {t['redchi2']:.3g} | {m['chi2_per_dof']:.3g} |")
    s = result.get("speed")
    if s:
        print(f"\n| 10^6 samples, in process | pylake 1.8.0 | otforce |\n|---|---|---|")
        print(f"| Lorentzian (no filter) | {s['pylake_fit_ms']:.0f} ms | {s['otforce_fit_ms']:.1f} ms |")
        print(f"| with the photodiode filter | {s['pylake_diode_fit_ms']:.0f} ms | {s['otforce_diode_fit_ms']:.1f} ms |")
        print(f"| baseline: numpy variance | {s['baseline_numpy_variance_ms']:.2f} ms | |")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--calibrate", required=True)
    parser.add_argument("--library", required=True)
    parser.add_argument("--venv", default=os.path.join(REPO, "build", "pylake-venv"))
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--markdown", action="store_true")
    parser.add_argument("--install", action="store_true", help="create the venv and install the peers")
    parser.add_argument("--no-speed", action="store_true")
    args = parser.parse_args()
    ensure_venv(os.path.abspath(args.venv), args.install)
    result = {"ctrap": ctrap(os.path.abspath(args.calibrate)),
              "tweezepy": tweezepy_example(os.path.abspath(args.calibrate))}
    if not args.no_speed:
        result["speed"] = speed(os.path.abspath(args.library), args.repeats)
    print(json.dumps(result))
    if args.markdown:
        markdown(result)
    # The real trace: our stiffness and Rd within one standard error of pylake's.
    t, m = result["ctrap"]
    ok = (abs(m["stiffness_pN_per_um"] - t["kappa"]) < t["err_kappa"] and
          abs(m["displacement_sensitivity_um_per_V"] - t["Rd"]) < t["err_Rd"])
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
