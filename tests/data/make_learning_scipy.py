#!/usr/bin/env python3
"""Writes learning_scipy.csv: noisy learning curves and scipy.optimize.curve_fit's fit of
y = a exp(-b x) + c to each, the reference test_learning checks libotforce against.

Made once with numpy 1.x/2.x and scipy from PyPI in a throwaway venv:
    python3 -m venv /tmp/scipy-venv && /tmp/scipy-venv/bin/pip install numpy scipy
    /tmp/scipy-venv/bin/python tests/data/make_learning_scipy.py > tests/data/learning_scipy.csv
curve_fit runs with tight tolerances so its own convergence error is far below the 1e-6
the test allows; errors are sqrt(diag(pcov)) with absolute_sigma=False.
"""
import numpy as np
import scipy
from scipy.optimize import curve_fit


def model(x, a, b, c):
    return a * np.exp(-b * x) + c


rng = np.random.default_rng(20091985)
cases = [  # (a, b, c, noise, trials)
    (0.58, 0.24, 0.52, 0.02, 20),   # the paper's Fig. 11 curve
    (0.58, 0.24, 0.52, 0.05, 20),
    (2.0, 0.5, 1.0, 0.05, 12),
    (1.2, 0.1, 0.3, 0.03, 30),
    (0.9, 0.35, 0.8, 0.01, 8),
    (5.0, 0.8, 2.0, 0.2, 15),
]
print(f"# made by make_learning_scipy.py with numpy {np.__version__}, scipy {scipy.__version__}")
print("case,n,a,b,c,a_err,b_err,c_err,r2,x...,y...")
for k, (a, b, c, noise, n) in enumerate(cases):
    x = np.arange(1, n + 1, dtype=float)
    y = model(x, a, b, c) + noise * rng.standard_normal(n)
    p, cov = curve_fit(model, x, y, p0=(a, b, c), xtol=1e-15, ftol=1e-15, gtol=1e-15,
                       maxfev=100000)
    err = np.sqrt(np.diag(cov))
    ssr = np.sum((y - model(x, *p)) ** 2)
    r2 = 1 - ssr / np.sum((y - y.mean()) ** 2)
    fields = [k, n, *p, *err, r2, *x, *y]
    print(",".join(repr(float(v)) if not isinstance(v, int) else str(v) for v in fields))
