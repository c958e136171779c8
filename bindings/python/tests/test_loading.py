"""Finding the library, and failing clearly when it is not there."""
import os
import subprocess
import sys
import pathlib

PACKAGE = str(pathlib.Path(__file__).resolve().parents[1])


def run(env_extra):
    env = dict(os.environ, PYTHONPATH=PACKAGE, **env_extra)
    return subprocess.run([sys.executable, "-c", "import otforce; print(otforce._library.lib._name)"],
                          capture_output=True, text=True, env=env, timeout=60)


def test_missing_library_is_a_clear_error():
    r = run({"OTFORCE_LIBRARY": "/nonexistent/libotforce.so.0"})
    assert r.returncode != 0
    assert "LibraryNotFoundError: OTFORCE_LIBRARY is '/nonexistent/libotforce.so.0'" in r.stderr


def test_explicit_library_is_used():
    r = run({})
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == os.environ["OTFORCE_LIBRARY"]
