"""pip's way into the Python module: builds the CMake target dynroute_python (pybind11, the same
build as `cmake --build`) and packages it with python/dynroute. No downloads: CMake finds pybind11,
Eigen and the rest where apt put them (cmake/debian_deps.sh lists them).

    python3 -m venv --system-site-packages venv && venv/bin/pip install --no-build-isolation .

DYNROUTE_PREBUILT_MODULE=<build>/python/dynroute/_dynroute...so packages a module built already
(for the same interpreter) instead of building one; the install test uses it.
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
    text = (ROOT / "include" / "dynroute" / "version.hpp").read_text()
    return ".".join(re.search(rf"#define DYNROUTE_VERSION_{part} (\d+)", text).group(1)
                    for part in ("MAJOR", "MINOR", "PATCH"))


def cmake_build(build_dir):
    """Configures the project with only the Python module and builds it; returns the module."""
    subprocess.run(["cmake", "-S", str(ROOT), "-B", str(build_dir), "-DCMAKE_BUILD_TYPE=Release",
                    f"-DPython3_EXECUTABLE={sys.executable}", "-DDYNROUTE_BUILD_TESTS=OFF",
                    "-DDYNROUTE_BUILD_EXAMPLES=OFF", "-DDYNROUTE_BUILD_BENCHMARKS=OFF",
                    "-DDYNROUTE_INSTALL=OFF"], check=True)
    subprocess.run(["cmake", "--build", str(build_dir), "--target", "dynroute_python", "-j",
                    str(os.cpu_count() or 2)], check=True)
    return next((build_dir / "python" / "dynroute").glob("_dynroute*"))


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        target = pathlib.Path(self.get_ext_fullpath(ext.name)).resolve()
        prebuilt = os.environ.get("DYNROUTE_PREBUILT_MODULE")
        built = (pathlib.Path(prebuilt) if prebuilt
                 else cmake_build(pathlib.Path(self.build_temp).resolve() / "cmake"))
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(built, target)


setup(
    name="dynroute",
    version=version(),
    description="Dynamic multi-vehicle route planning on road networks (dynroute's Python module)",
    license="MIT",
    python_requires=">=3.8",
    install_requires=["numpy"],
    package_dir={"": "python"},
    packages=["dynroute"],
    package_data={"dynroute": ["*.pyi", "py.typed"]},
    ext_modules=[Extension("dynroute._dynroute", sources=[])],
    cmdclass={"build_ext": CMakeBuild},
    zip_safe=False,
)
