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


def paper_scene(site=0):
    """The paper's Experiment I layout: an anchor, the trapped mobile sphere and an
    obstacle, binding sites at 0 and 180 deg."""
    import otforce
    s = otforce.Scene()
    s.add_sphere(1, otforce.Role.ANCHOR, [20, 20, 1.9], 1.845)
    s.add_sphere(2, otforce.Role.MOBILE, [35, 12, 1.9], 1.75)
    s.add_sphere(3, otforce.Role.OBSTACLE, [27, 17, 1.9], 1.8)
    s.set_trapped(2)
    s.set_pattern(1, [0.0, 180.0])
    s.select_site(site)
    s.commit()
    return s
