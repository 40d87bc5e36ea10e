"""dynroute.sumo.Navigator in a Python TraCI loop against dynroute-sumo: the same run gives the
same decisions.jsonl and the same metrics.json outside "timing" (and the command line in its
provenance), through libsumo's Python module and through traci; errors of the user's module and
of the lifecycle are reported, never crash."""

import json
import os
import pathlib
import subprocess
import sys

import pytest
import traci

import dynroute
from conftest import needs

EXAMPLES = pathlib.Path(__file__).resolve().parents[2] / "examples" / "python"
TOOL = os.environ.get("DYNROUTE_SUMO_TOOL", "")


def python_loop(cfg, out, module="libsumo", *extra):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in sys.path if p))
    done = subprocess.run([sys.executable, str(EXAMPLES / "traci_loop.py"), str(cfg), "--module",
                           module, "--out", str(out), *extra], capture_output=True, text=True,
                          env=env, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    return done.stdout


def tool_run(cfg, out, *extra):
    needs("dynroute-sumo (DYNROUTE_SUMO_TOOL)", TOOL and pathlib.Path(TOOL).exists())
    done = subprocess.run([TOOL, "--sumocfg", str(cfg), "--policy", "bayes", "--penetration",
                           "0.3", "--seed", "1", "--out", str(out), *extra],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]


def metrics_outside_timing(out):
    m = json.loads((out / "metrics.json").read_text())
    timing = m.pop("timing")
    command = m["provenance"].pop("command")
    return m, timing, command


def assert_same_run(tool_out, py_out, backend):
    assert (py_out / "decisions.jsonl").read_bytes() == (tool_out / "decisions.jsonl").read_bytes()
    tool_metrics, _, tool_command = metrics_outside_timing(tool_out)
    py_metrics, py_timing, py_command = metrics_outside_timing(py_out)
    assert py_metrics == tool_metrics
    assert py_timing["backend"] == backend
    assert tool_command.startswith(TOOL) and py_command.startswith("dynroute.sumo.Navigator(")
    assert py_metrics["decisions"]["count"] > 0


def test_a_libsumo_loop_gives_dynroute_sumos_run(scenario, tmp_path):
    tool_run(scenario, tmp_path / "tool")
    out = python_loop(scenario, tmp_path / "py")
    assert_same_run(tmp_path / "tool", tmp_path / "py", "python:libsumo")
    assert "decisions; controlled vehicles:" in out


def test_a_libsumo_loop_gives_dynroute_sumos_run_on_grid4x4(shared, tmp_path):
    cfg = shared / "data" / "resco" / "grid4x4" / "grid4x4.sumocfg"
    tool_run(cfg, tmp_path / "tool")
    python_loop(cfg, tmp_path / "py")
    assert_same_run(tmp_path / "tool", tmp_path / "py", "python:libsumo")


def test_a_traci_loop_gives_the_same_decisions(scenario, tmp_path):
    tool_run(scenario, tmp_path / "tool", "--end", "300")
    python_loop(scenario, tmp_path / "py", "traci", "--end", "300")
    assert_same_run(tmp_path / "tool", tmp_path / "py", "python:traci")


PROXY = """
import sys, libsumo, dynroute

class Domain:
    def __init__(self, inner, fail):
        self._inner, self._fail = inner, fail
    def __getattr__(self, name):
        f = getattr(self._inner, name)
        if name not in self._fail:
            return f
        def failing(*args):
            if libsumo.simulation.getTime() >= 60:
                raise self._fail[name]
            return f(*args)
        return failing

class Proxy:
    __name__ = "proxy"
    TraCIException, FatalTraCIError = libsumo.TraCIException, libsumo.FatalTraCIError
    getVersion = staticmethod(libsumo.getVersion)
    def __init__(self, fail_vehicle, fail_simulation):
        self.simulation = Domain(libsumo.simulation, fail_simulation)
        self.vehicle = Domain(libsumo.vehicle, fail_vehicle)
        self.edge, self.lane, self.trafficlight = libsumo.edge, libsumo.lane, libsumo.trafficlight

kind = sys.argv[2]
if kind == "python-error":
    proxy = Proxy({"getRoadID": ZeroDivisionError("a bug in the user's module")}, {})
else:
    proxy = Proxy({}, {"getDepartedIDList": libsumo.FatalTraCIError("SUMO went away")})
nav = dynroute.sumo.Navigator(proxy, sys.argv[1], out=sys.argv[3])
libsumo.start(["sumo"] + nav.sumo_args())
try:
    while not nav.finished:
        libsumo.simulationStep()
        nav.step()
except ZeroDivisionError as e:
    print("passed through:", e)
libsumo.close()
m = nav.close()
print("complete", m["complete"], "failure", nav.failure)
"""


def run_proxy(scenario, kind, out):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in sys.path if p))
    done = subprocess.run([sys.executable, "-c", PROXY, str(scenario), kind, str(out)],
                          capture_output=True, text=True, env=env, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    return done.stdout


def test_a_python_error_in_the_module_passes_through_the_step(scenario, tmp_path):
    out = run_proxy(scenario, "python-error", tmp_path / "run")
    assert "passed through: a bug in the user's module" in out


def test_a_fatal_traci_error_mid_run_ends_the_run_and_keeps_its_metrics(scenario, tmp_path):
    out = run_proxy(scenario, "fatal", tmp_path / "run")
    assert "complete False failure SUMO: SUMO went away" in out
    m = json.loads((tmp_path / "run" / "metrics.json").read_text())
    assert m["complete"] is False and 59 <= m["end"] <= 61
    assert (tmp_path / "run" / "decisions.jsonl").exists()


def test_bad_modules_and_options_are_named(scenario, tmp_path):
    with pytest.raises(dynroute.InvalidArgument, match="the TraCI module has no simulation"):
        dynroute.sumo.Navigator(object(), scenario, out=tmp_path)
    with pytest.raises(dynroute.InvalidArgument, match="--policy"):
        dynroute.sumo.Navigator(traci, scenario, policy="fastest", out=tmp_path)
    with pytest.raises(dynroute.InvalidArgument, match="--penetration"):
        dynroute.sumo.Navigator(traci, scenario, penetration="most", out=tmp_path)
    with pytest.raises(dynroute.InvalidArgument, match="runs on one thread"):
        dynroute.sumo.Navigator(traci, scenario, threads=2, out=tmp_path)
    with pytest.raises(dynroute.InvalidArgument, match="not expected: 1 --no-such-option"):
        dynroute.sumo.Navigator(traci, scenario, no_such_option=1, out=tmp_path)
    with pytest.raises(dynroute.ParseError, match="absent.sumocfg"):
        dynroute.sumo.Navigator(traci, tmp_path / "absent.sumocfg", out=tmp_path)


def test_stepping_before_sumo_runs_says_to_start_it(scenario, tmp_path):
    nav = dynroute.sumo.Navigator(traci, scenario, out=tmp_path)
    assert nav.sumo_args()[:2] == ["-c", str(scenario)]
    assert "--tripinfo-output" in nav.sumo_args() and "--seed" in nav.sumo_args()
    assert nav.args[:2] == ["--sumocfg", str(scenario)]
    with pytest.raises(dynroute.Error, match=r"start SUMO first: traci.start"):
        nav.finished
    with pytest.raises(dynroute.Error, match=r"start SUMO first"):
        nav.step()
