"""The tests run against the library named by OTFORCE_LIBRARY (ctest sets it) and read
the headers and vectors of the source tree."""
import json
import pathlib
import sys

import pytest

SOURCE = pathlib.Path(__file__).resolve().parents[3]
sys.path.insert(0, str(SOURCE / "tests" / "abi"))


@pytest.fixture(scope="session")
def vectors():
    return json.loads((SOURCE / "tests" / "data" / "vectors.json").read_text())


def close_to(actual, expected, tol):
    """Elementwise |a - e| <= relative * |e| + absolute: the shared vectors' rule."""
    import numpy as np
    a, e = np.asarray(actual, dtype=float), np.asarray(expected, dtype=float)
    return bool(np.all(np.abs(a - e) <= tol["relative"] * np.abs(e) + tol["absolute"]))
