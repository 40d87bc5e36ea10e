"""The package installed the two documented ways, then imported from where it went, outside the
source and build trees: `cmake --install` into a prefix, and `pip install --no-build-isolation`
into a venv made with --system-site-packages (no downloads: --no-index). The pip test packages
the module the build made (DYNROUTE_PREBUILT_MODULE, see setup.py) rather than compiling it again."""

import os
import pathlib
import subprocess
import sys
import sysconfig

import pytest

import dynroute
from conftest import needs

ROOT = pathlib.Path(__file__).resolve().parents[2]
BUILD = pathlib.Path(os.environ.get("DYNROUTE_BUILD_DIR", ""))

CHECK = """
import sys, dynroute
print(dynroute.__file__)
g = dynroute.grid(20, 20)
print([p.cost for p in dynroute.KShortestPaths(g).paths(0, 399, 3)])
print(hasattr(dynroute, "sumo") and hasattr(dynroute.sumo, "Navigator"))
"""


def run_check(python, cwd, env):
    done = subprocess.run([str(python), "-c", CHECK], cwd=cwd, env=env, capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    return done.stdout.splitlines()


def clean_env():
    env = dict(os.environ)
    env.pop("PYTHONPATH", None)
    return env


def expected_costs():
    return str([p.cost for p in dynroute.KShortestPaths(dynroute.grid(20, 20)).paths(0, 399, 3)])


def test_cmake_install_puts_an_importable_package_under_the_prefix(tmp_path):
    needs("the build folder (DYNROUTE_BUILD_DIR)", (BUILD / "CMakeCache.txt").exists())
    prefix = tmp_path / "prefix"
    subprocess.run(["cmake", "--install", str(BUILD), "--prefix", str(prefix)], check=True,
                   capture_output=True)
    platlib = pathlib.Path(sysconfig.get_path("platlib", vars={"base": str(prefix),
                                                               "platbase": str(prefix)}))
    assert (platlib / "dynroute" / "_dynroute.pyi").exists()
    env = clean_env()
    env["PYTHONPATH"] = str(platlib)
    where, costs, has_sumo = run_check(sys.executable, tmp_path, env)
    assert where.startswith(str(platlib))
    assert costs == expected_costs() and has_sumo == "True"


def test_pip_installs_into_a_venv_without_downloads(tmp_path):
    module = pathlib.Path(dynroute._dynroute.__file__)
    venv = tmp_path / "venv"
    made = subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", str(venv)],
                          capture_output=True, text=True)
    needs("python3 -m venv (apt-get install python3-venv)", made.returncode == 0)
    env = clean_env()
    env["DYNROUTE_PREBUILT_MODULE"] = str(module)
    env["PIP_NO_INDEX"] = "1"
    done = subprocess.run([str(venv / "bin" / "pip"), "install", "--no-build-isolation",
                           "--no-index", str(ROOT)], cwd=tmp_path, env=env, capture_output=True,
                          text=True, timeout=300)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    env.pop("DYNROUTE_PREBUILT_MODULE")
    where, costs, has_sumo = run_check(venv / "bin" / "python", tmp_path, env)
    assert where.startswith(str(venv))
    assert costs == expected_costs() and has_sumo == "True"
    shown = subprocess.run([str(venv / "bin" / "pip"), "show", "dynroute"], env=env,
                           capture_output=True, text=True).stdout
    assert f"Version: {dynroute.__version__}" in shown
