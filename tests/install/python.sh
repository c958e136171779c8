#!/bin/sh
# pip installs bindings/python into a fresh virtual environment (offline: no index, no
# build isolation) and imports it against the library installed in a scratch prefix,
# found through pkg-config - not the build tree, not OTFORCE_LIBRARY.
# usage: python.sh BUILD_DIR PACKAGE_DIR WORK_DIR PYTHON
set -eu
build_dir=$1 package=$2 work=$3 python=$4
rm -rf "$work"
mkdir -p "$work"
prefix="$work/prefix"
cmake --install "$build_dir" --prefix "$prefix" > "$work/install.log"
pc=$(dirname "$(find "$prefix" -name otforce.pc | head -n 1)")

# The Debian pip (python3-pip) serves the venv through its system site packages: making
# the venv without its own pip takes 0.2 s instead of 7.
"$python" -m venv --system-site-packages --without-pip "$work/venv"
"$work/venv/bin/python" -m pip install -q --no-index --no-build-isolation --no-deps \
  "$package" > "$work/pip.log" 2>&1 || { cat "$work/pip.log"; exit 1; }

unset OTFORCE_LIBRARY OTFORCE_DRIVERS_LIBRARY
cd "$work"
PKG_CONFIG_PATH="$pc" "$work/venv/bin/python" - "$prefix" <<'PY'
import os, sys
import otforce
prefix = os.path.realpath(sys.argv[1])
where = os.path.realpath(otforce._library.lib._name)
assert where.startswith(prefix), f"loaded {where}, not the library installed in {prefix}"
assert os.path.realpath(otforce.__file__).startswith(os.path.realpath(sys.prefix)), otforce.__file__
f = otforce.physics.wall_factor(1.75, 1.925)
assert abs(f - 2.36026) < 1e-4, f
print(f"installed otforce {otforce.__version__} uses {where}: Faxen at h/r 1.1 is {f:.5f}")
PY
