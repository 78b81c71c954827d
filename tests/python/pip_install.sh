#!/usr/bin/env bash
# pip install . as docs/python.md gives it, offline with Debian's setuptools, into a fresh venv;
# then `import tricept` from another folder, an analysis and design's NSGA-II module from the
# installed package. The CMake tree the suite was built in is reused (TRICEPT_CMAKE_BUILD_DIR:
# setup.py builds its target there, nothing to do, and installs its products), so the test
# checks the packaging, not a second compile; `pip install .` without it configures and builds
# build-python/ itself (docs/python.md).
#   pip_install.sh SOURCE BUILD PYTHON
set -euo pipefail
src=$1 build=$2 python=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$python" -m venv --system-site-packages "$work/v"
TRICEPT_CMAKE_BUILD_DIR="$build" "$work/v/bin/pip" install --no-build-isolation --no-index --quiet "$src"
cd "$work"  # not the source tree: the installed package is the one imported
"$work/v/bin/python" - <<'PY'
import os, sys, tricept
path = os.path.dirname(tricept.__file__)
assert "/v/lib/" in path, f"tricept imported from {path}, not the venv"
names = sorted(os.listdir(path))
assert any(n.startswith("_tricept") and n.endswith(".so") for n in names), names
assert {"__init__.py", "__init__.pyi", "py.typed", "libtricept_nsga2.so"} <= set(names), names
m = tricept.Machine.paper()
d = m.point([2.0, 0.0, 685.0])
assert d["status"] == "ok" and d["largest_standard_uncertainty"] > 0
spec = os.path.join(os.getcwd(), "spec.yaml")
open(spec, "w").write("""base: paper
parameters: {machine.base_radius: [320, 340]}
constraints: {cube: {center: [2, 0, 685], side: 80}}
objectives: [sqrt_lambda_max, side]
search: {screening: 8, population: 8, generations: 1, seed: 1}
""")
front = tricept.design(spec, os.path.join(os.getcwd(), "out"), threads=1)
assert front["front"], front
print("pip_install: tricept", tricept.__version__, "from", path, "ok")
PY
