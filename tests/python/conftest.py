"""Fixtures of the Python tests: the package from the build tree, small SUMO nets, ../shared.

Run by ctest (test `python_pytest`), which puts <build>/python first on sys.path; by hand:
    PYTHONPATH=build/werror/python python3 -m pytest tests/python
"""

import os
import pathlib
import random
import shutil
import subprocess
import sys

import pytest

SHARED = pathlib.Path(
    os.environ.get("DYNROUTE_SHARED_DIR", pathlib.Path(__file__).resolve().parents[3] / "shared")
)


def needs(what, available):
    """Skips the test when `what` is missing; under CI=true (where everything must run) fails."""
    if available:
        return
    if os.environ.get("CI") == "true":
        pytest.fail(f"CI=true, but {what} is missing")
    pytest.skip(f"{what} is missing")


@pytest.fixture(scope="session")
def shared():
    """The shared data folder (../shared beside the clone, or $DYNROUTE_SHARED_DIR)."""
    needs(f"the shared data folder {SHARED}", SHARED.is_dir())
    return SHARED


@pytest.fixture(scope="session")
def grid_net_file(tmp_path_factory):
    """A 4 x 4 SUMO grid (netgenerate, 200 m blocks, traffic lights), written once per run."""
    needs("netgenerate (apt-get install sumo)", shutil.which("netgenerate") is not None)
    out = tmp_path_factory.mktemp("grid") / "grid.net.xml"
    subprocess.run(
        ["netgenerate", "--grid", "--grid.number", "4", "--grid.length", "200",
         "--default-junction-type", "traffic_light", "--no-turnarounds", "true",
         "--output-file", str(out)],
        check=True, capture_output=True)
    return out


@pytest.fixture
def rng():
    return random.Random(20261221)


@pytest.fixture(scope="session")
def scenario(tmp_path_factory, grid_net_file):
    """The generated 4 x 4 grid with 10 minutes of random trips (SUMO's randomTrips.py, seed 7)."""
    out = tmp_path_factory.mktemp("scenario")
    trips = out / "trips.xml"
    tool = pathlib.Path(os.environ.get("SUMO_HOME", "/usr/share/sumo")) / "tools" / "randomTrips.py"
    needs(f"{tool} (apt-get install sumo-tools)", tool.exists())
    subprocess.run([sys.executable, str(tool), "-n", str(grid_net_file), "-o", str(trips),
                    "-e", "600", "-p", "1.5", "--seed", "7", "--min-distance", "300"],
                   check=True, capture_output=True)
    cfg = out / "grid.sumocfg"
    cfg.write_text(f"""<configuration>
  <input><net-file value="{grid_net_file}"/><route-files value="{trips}"/></input>
  <time><begin value="0"/><end value="600"/></time>
</configuration>
""")
    return cfg
