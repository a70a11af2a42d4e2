"""Builds the Python package `hddcal` through the project's CMake build (README.md, "Python").

pip install --no-build-isolation .            configures and builds build/pip (the library and
                                               the native module; minutes on two cores)
HDDCAL_CMAKE_BUILD_DIR=build pip install ...  reuses a tree configured with
                                               -DHDDCAL_BUILD_PYTHON=ON (the test command's)

The package is what that build writes to BUILD/python/hddcal: __init__.py (the version filled
in), the type stubs, py.typed and the native module _hddcal.
"""
import os
import pathlib
import re
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = pathlib.Path(__file__).resolve().parent


def version():
    m = re.search(r"project\(hddcal VERSION ([0-9.]+)", (ROOT / "CMakeLists.txt").read_text())
    if not m:
        sys.exit("setup.py: no project(hddcal VERSION ...) in CMakeLists.txt")
    return m.group(1)


class CMakeBuild(build_ext):
    """Runs CMake for the native module and copies the built package into the wheel's tree."""

    def run(self):
        given = os.environ.get("HDDCAL_CMAKE_BUILD_DIR")
        build = pathlib.Path(given).resolve() if given else ROOT / "build" / "pip"
        if given and not (build / "CMakeCache.txt").exists():
            sys.exit(f"setup.py: HDDCAL_CMAKE_BUILD_DIR={given} is not a configured CMake build")
        if not given:
            subprocess.check_call(["cmake", "-S", str(ROOT), "-B", str(build), "-DCMAKE_BUILD_TYPE=Release",
                                   "-DHDDCAL_BUILD_PYTHON=ON", "-DHDDCAL_BUILD_TESTS=OFF",
                                   "-DHDDCAL_BUILD_BENCHMARKS=OFF", f"-DPython_EXECUTABLE={sys.executable}"]
                                  + (["-G", "Ninja"] if shutil.which("ninja") else []))
        jobs = os.environ.get("CMAKE_BUILD_PARALLEL_LEVEL", str(os.cpu_count() or 1))
        subprocess.check_call(["cmake", "--build", str(build), "--target", "hddcal_python", "-j", jobs])
        package = build / "python" / "hddcal"
        if not any(package.glob("_hddcal*.so")):
            sys.exit(f"setup.py: the build made no native module in {package}")
        out = pathlib.Path(self.build_lib) / "hddcal"
        out.mkdir(parents=True, exist_ok=True)
        for f in package.iterdir():
            if f.is_file():
                shutil.copy2(f, out / f.name)


setup(
    version=version(),
    packages=[],
    ext_modules=[Extension("hddcal._hddcal", sources=[])],
    cmdclass={"build_ext": CMakeBuild},
    zip_safe=False,
    # setuptools' own work apart from the CMake trees.
    options={"build": {"build_base": "build/setuptools"}, "egg_info": {"egg_base": "build"}},
)
