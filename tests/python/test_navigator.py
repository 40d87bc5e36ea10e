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
    # SUMO's routes with exit times (for compare --map), in the run's own folder
    assert m["provenance"].pop("vehroutes") == str(out / "vehroutes.xml")
    assert (out / "vehroutes.xml").stat().st_size > 0
    return m, timing, command


def assert_same_run(tool_out, py_out, backend):
    for name in ("decisions.jsonl", "outcomes.jsonl"):
        assert (py_out / name).read_bytes() == (tool_out / name).read_bytes(), name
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
    # The example's reward line sums what nav.step() returned: outcomes.jsonl's reached ones.
    lines = (tmp_path / "py" / "outcomes.jsonl").read_text().splitlines()
    reached = [o["realised_s"] for o in map(json.loads, lines) if o["status"] == "reached"]
    assert (f"{len(reached)} decisions reached their targets, {sum(reached) / len(reached):.1f} s "
            "after the decision on average") in out


def test_a_libsumo_loop_gives_dynroute_sumos_run_on_grid4x4(shared, tmp_path):
    cfg = shared / "data" / "resco" / "grid4x4" / "grid4x4.sumocfg"
    tool_run(cfg, tmp_path / "tool")
    python_loop(cfg, tmp_path / "py")
    assert_same_run(tmp_path / "tool", tmp_path / "py", "python:libsumo")


def test_a_traci_loop_gives_the_same_decisions(scenario, tmp_path):
    tool_run(scenario, tmp_path / "tool", "--end", "120")
    python_loop(scenario, tmp_path / "py", "traci", "--end", "120")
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
    # The run ended there: a later step does nothing, and the run is finished.
    print("after:", nav.step(), nav.finished)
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
    assert "after: [] True" in out
    assert "complete False failure interrupted: ZeroDivisionError: a bug in the user's module" in out
    m = json.loads((tmp_path / "run" / "metrics.json").read_text())
    decisions = (tmp_path / "run" / "decisions.jsonl").read_text().splitlines()
    outcomes = [json.loads(line) for line in (tmp_path / "run" / "outcomes.jsonl").open()]
    assert m["complete"] is False and len(decisions) == m["decisions"]["count"] > 0
    assert sorted(o["decision"] for o in outcomes) == list(range(len(decisions)))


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


class FakeSumo:
    """A TraCI-shaped module with no SUMO behind it: time 0, nothing expected (so the run is over
    at once), every call logged with the module's name. getVersion may sleep or raise."""

    class TraCIException(Exception):
        pass

    class FatalTraCIError(Exception):
        pass

    def __init__(self, name, log, version=None):
        self.__name__ = name
        self._version = version or (lambda: (21, "SUMO fake"))
        answers = {"getTime": 0.0, "getDeltaT": 1.0, "getMinExpectedNumber": 0}

        def domain(domain_name):
            def call(fn):
                def answer(*args):
                    log.append((name, domain_name + "." + fn))
                    return answers.get(fn, [])
                return answer
            return type(domain_name, (), {"__getattr__": lambda self, fn: call(fn)})()

        for d in ("simulation", "vehicle", "edge", "lane", "trafficlight"):
            setattr(self, d, domain(d))

    def getVersion(self):
        return self._version()


def test_python_errors_at_start_pass_through(scenario, tmp_path):
    def interrupted():
        raise KeyboardInterrupt

    nav = dynroute.sumo.Navigator(FakeSumo("fake", [], interrupted), scenario, out=tmp_path)
    with pytest.raises(KeyboardInterrupt):
        nav.finished


def test_a_fatal_error_at_start_says_to_start_sumo(scenario, tmp_path):
    def not_connected():
        raise FakeSumo.FatalTraCIError("Not connected.")

    nav = dynroute.sumo.Navigator(FakeSumo("fake", [], not_connected), scenario, out=tmp_path)
    with pytest.raises(dynroute.Error, match=r"^Not connected\. \(start SUMO first"):
        nav.finished


def test_the_lifecycle_after_the_end(scenario, tmp_path):
    nav = dynroute.sumo.Navigator(FakeSumo("fake", []), scenario, out=tmp_path)
    with pytest.raises(dynroute.InvalidArgument, match="the run never started"):
        nav.close()
    assert nav.finished  # nothing expected: over at once
    (tmp_path / "tripinfo.xml").write_text("<tripinfos/>\n")  # what SUMO would have written
    metrics = nav.close()
    assert metrics["complete"] and metrics["groups"]["all"]["count"] == 0
    assert nav.finished
    with pytest.raises(dynroute.InvalidArgument, match="the run is closed"):
        nav.step()
    with pytest.raises(dynroute.InvalidArgument, match="closed already"):
        nav.close()


def test_navigators_in_two_threads_call_their_own_modules(scenario, tmp_path):
    import threading
    import time as clock

    log, results = [], {}

    def slow_version():
        clock.sleep(0.2)  # (releases the GIL: the other thread runs its navigator meanwhile)
        return (21, "SUMO fake")

    def run(name):
        nav = dynroute.sumo.Navigator(FakeSumo(name, log, slow_version), scenario,
                                      out=tmp_path / name)
        results[name] = nav.finished

    threads = [threading.Thread(target=run, args=(n,)) for n in ("one", "two")]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert results == {"one": True, "two": True}
    assert {name for name, _ in log} == {"one", "two"}
    # Each module saw the same calls: its own navigator's, none of the other's.
    assert sorted(c for n, c in log if n == "one") == sorted(c for n, c in log if n == "two")


def test_a_policy_calling_back_into_its_run_is_refused(scenario, tmp_path):
    script = """
import sys, libsumo, dynroute
holder = {}
def meddling(decision):
    holder["nav"].close()  # from inside the run's own step
nav = dynroute.sumo.Navigator(libsumo, sys.argv[1], policy=meddling, out=sys.argv[2], end=150)
holder["nav"] = nav
libsumo.start(["sumo"] + nav.sumo_args())
while not nav.finished:
    libsumo.simulationStep()
    nav.step()
libsumo.close()
m = nav.close()
print(m["python_policy"]["fallbacks"]["raised"], m["decisions"]["count"])
"""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in sys.path if p))
    done = subprocess.run([sys.executable, "-c", script, str(scenario), str(tmp_path)],
                          capture_output=True, text=True, env=env, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    raised, count = map(int, done.stdout.split()[-2:])
    assert raised == count > 0
    lines = (tmp_path / "decisions.jsonl").read_text().splitlines()
    assert all("the run is inside its own step" in line for line in lines)


def test_help_is_not_an_option(scenario, tmp_path):
    with pytest.raises(dynroute.InvalidArgument, match="dynroute-sumo --help lists them"):
        dynroute.sumo.Navigator(traci, scenario, help=True, out=tmp_path)


def test_an_end_before_the_begin_is_named(scenario, tmp_path):
    cfg = tmp_path / "late.sumocfg"
    cfg.write_text(scenario.read_text().replace('<begin value="0"/>', '<begin value="1000"/>'))
    with pytest.raises(dynroute.InvalidArgument,
                       match=r"--end 900\.0+ is not after the scenario's begin 1000"):
        dynroute.sumo.Navigator(traci, cfg, end=900, out=tmp_path / "run")
