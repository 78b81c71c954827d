"""pip install . : the Python package `tricept`, its C++ module built by CMake (the way pybind11's
cmake_example does it: setuptools drives CMake), offline with Debian's setuptools:

    python3 -m venv --system-site-packages v && v/bin/pip install --no-build-isolation .

The packages of tools/install-deps.sh must be installed (Eigen, Ceres, yaml-cpp, pybind11, pagmo,
...). CMake's build folder is build-python/ in the source tree (a second install is incremental),
or $TRICEPT_CMAKE_BUILD_DIR; $TRICEPT_CMAKE_ARGS adds options (e.g. -DTRICEPT_WITH_MPI=OFF), and
the build uses $CMAKE_BUILD_PARALLEL_LEVEL jobs (default: the cores).
"""
import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = Path(__file__).resolve().parent
VERSION = re.search(r'kVersion = "([^"]+)"', (ROOT / "include/tricept/version.hpp").read_text()).group(1)


class CMakeExtension(Extension):
    """The module tricept._tricept, made by CMake's target tricept_python."""

    def __init__(self, name: str):
        super().__init__(name, sources=[])


class CMakeBuild(build_ext):
    def build_extension(self, ext: Extension) -> None:
        package_dir = Path(self.get_ext_fullpath(ext.name)).resolve().parent  # where tricept/ is assembled
        build = Path(os.environ.get("TRICEPT_CMAKE_BUILD_DIR", ROOT / "build-python")).resolve()
        configure = ["cmake", "-S", str(ROOT), "-B", str(build), "-DCMAKE_BUILD_TYPE=Release",
                     f"-DPython_EXECUTABLE={sys.executable}", "-DTRICEPT_BUILD_PYTHON=ON", "-DTRICEPT_BUILD_CLI=OFF",
                     "-DTRICEPT_BUILD_TESTS=OFF", "-DTRICEPT_BUILD_BENCH=OFF",
                     *shlex.split(os.environ.get("TRICEPT_CMAKE_ARGS", ""))]
        if "TRICEPT_CMAKE_BUILD_DIR" in os.environ and (build / "CMakeCache.txt").exists():
            configure = None  # a tree the caller configured: build in it as it is
        if configure:
            subprocess.run(configure, check=True)
        jobs = os.environ.get("CMAKE_BUILD_PARALLEL_LEVEL", str(os.cpu_count() or 1))
        subprocess.run(["cmake", "--build", str(build), "--target", "tricept_python", "-j", jobs], check=True)
        built = build / "python" / "tricept"
        modules = sorted(built.glob("_tricept*.so"))
        if len(modules) != 1:
            raise RuntimeError(f"tricept: expected one _tricept module in {built}, found {[m.name for m in modules]}")
        package_dir.mkdir(parents=True, exist_ok=True)
        shutil.copy2(modules[0], Path(self.get_ext_fullpath(ext.name)))
        # design's NSGA-II module, loaded from beside _tricept (src/design/search.cpp).
        shutil.copy2(built / "libtricept_nsga2.so", package_dir / "libtricept_nsga2.so")


setup(
    name="tricept",
    version=VERSION,
    description="Kinematics and positioning uncertainty (GUM) of Tricept-type parallel kinematic machines",
    long_description=(ROOT / "docs/python.md").read_text(),
    long_description_content_type="text/markdown",
    license="see the repository",
    python_requires=">=3.9",
    install_requires=["numpy"],
    packages=["tricept"],
    package_dir={"": "src/python"},
    package_data={"tricept": ["__init__.pyi", "py.typed"]},
    ext_modules=[CMakeExtension("tricept._tricept")],
    cmdclass={"build_ext": CMakeBuild},
    zip_safe=False,
)
