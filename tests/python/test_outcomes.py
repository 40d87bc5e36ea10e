"""Each decision's outcome (what nav.step() returns and outcomes.jsonl holds) against the run as the
user's own loop sees it through libsumo: where every vehicle is after every step, who arrived and
who started a teleport. The oracle reads each decision's outcome off that whole trace; a second
run is disturbed (short teleport time, vehicles removed by TraCI) so that vehicles vanish too."""

import json
import math
import os
import subprocess
import sys

import pytest

from conftest import needs

try:
    import libsumo  # noqa: F401  (the traced runs import it in their own process)
except ImportError:
    libsumo = None

TRACE = """
import json, sys, libsumo, dynroute
scenario, policy, out, disturbed = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4] == "1"
extra = {"sumo_args": ["--time-to-teleport", "25"]} if disturbed else {}
nav = dynroute.sumo.Navigator(libsumo, scenario, policy=policy, penetration=0.5, seed=1, out=out,
                              **extra)
libsumo.start(["sumo"] + nav.sumo_args())
trace, returned, destination = [], [], {}
while not nav.finished:
    libsumo.simulationStep()
    now = libsumo.simulation.getTime()
    roads = {}
    for v in libsumo.vehicle.getIDList():
        roads[v] = libsumo.vehicle.getRoadID(v)
        destination[v] = libsumo.vehicle.getRoute(v)[-1]
    trace.append((now, roads, list(libsumo.simulation.getArrivedIDList()),
                  list(libsumo.simulation.getStartingTeleportIDList())))
    returned += [(now, o) for o in nav.step()]
    if disturbed and int(now) % 15 == 0 and roads:
        libsumo.vehicle.remove(sorted(roads)[int(now) % len(roads)])  # seen removed next step
libsumo.close()
metrics = nav.close()
with open(out + "/trace.json", "w") as f:
    json.dump({"trace": trace, "returned": returned, "destination": destination,
               "metrics": metrics}, f)
"""


def traced_run(scenario, out, policy, disturbed=False):
    """The navigator in a libsumo loop (its own process: one SUMO per process) that records, after
    each step, every vehicle's road and its route's last edge, the arrivals and the teleports, and
    what nav.step() returned with the step's time."""
    needs("SUMO's Python libsumo (apt-get install sumo)", libsumo is not None)
    out.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in sys.path if p))
    done = subprocess.run([sys.executable, "-c", TRACE, str(scenario), policy, str(out),
                           "1" if disturbed else "0"],
                          capture_output=True, text=True, env=env, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    run = json.loads((out / "trace.json").read_text())
    return run["trace"], run["returned"], run["destination"], run["metrics"]


@pytest.fixture(scope="module", params=["plain", "disturbed"])
def bayes_run(request, scenario, tmp_path_factory):
    out = tmp_path_factory.mktemp(request.param)
    return out, request.param, traced_run(scenario, out, "bayes", request.param == "disturbed")


def edge_of(road):
    return road if road and not road.startswith(":") else None


def expected_outcome(number, decision, later_time, trace, destination, end):
    """One decision's outcome, read off the trace after it; later_time: its vehicle's next
    decision (None: none)."""
    chosen = decision["candidates"][decision["chosen"]]
    vehicle, target, start = decision["vehicle"], chosen["edges"][-1], chosen["edges"][0]
    t0 = decision["time"]
    outcome = {"decision": number, "vehicle": vehicle, "target": target, "decided_at": t0,
               "expected_s": chosen["expected_time"], "applied": decision["applied"],
               "left_at": None}

    def done(time, status):
        if status == "reached" and outcome["left_at"] is None:
            outcome["left_at"] = time
        outcome.update(status=status, resolved_at=time)
        return outcome

    been, last = False, None
    for time, roads, arrived, teleports in trace:
        if time <= t0:
            continue
        if later_time is not None and time > later_time:
            return done(later_time, "superseded")
        if vehicle in roads:
            edge = edge_of(roads[vehicle])
            if outcome["left_at"] is None and edge != start:
                outcome["left_at"] = time
            if been and edge != target:
                return done(time, "reached")
            been = been or edge == target
            last = edge
        if vehicle in arrived:
            on = last == target or destination[vehicle] == target
            return done(time, "reached" if on else "arrived")
        if vehicle in teleports:
            return done(time, "vanished")
        if later_time is not None and time == later_time:
            return done(later_time, "superseded")
        if vehicle not in roads:  # gone without a word: removed by TraCI
            return done(time, "vanished")
    if later_time is not None:
        return done(later_time, "superseded")
    return done(end, "unfinished")


def oracle(decisions, trace, destination, end):
    next_time = {}
    later = [None] * len(decisions)
    for i in range(len(decisions) - 1, -1, -1):
        later[i] = next_time.get(decisions[i]["vehicle"])
        next_time[decisions[i]["vehicle"]] = decisions[i]["time"]
    return [expected_outcome(i, d, later[i], trace, destination, end)
            for i, d in enumerate(decisions)]


def trace_teleports(trace, time):
    return next(teleports for t, _, _, teleports in trace if t == time)


def read_lines(path):
    return [json.loads(line) for line in path.read_text().splitlines()]


def test_every_decisions_outcome_is_what_the_run_shows(bayes_run):
    out, kind, (trace, returned, destination, metrics) = bayes_run
    decisions = read_lines(out / "decisions.jsonl")
    written = read_lines(out / "outcomes.jsonl")
    assert len(decisions) > 20
    # nav.step() returned each outcome in the step it resolved, in outcomes.jsonl's order; the
    # ones the end left unfinished are only written.
    assert [o for _, o in returned] == written[:len(returned)]
    assert all(o["resolved_at"] == now and o["status"] != "unfinished" for now, o in returned)
    assert all(o["status"] == "unfinished" for o in written[len(returned):])
    by_number = {o["decision"]: o for o in written}
    assert sorted(by_number) == list(range(len(decisions)))
    for expected in oracle(decisions, trace, destination, trace[-1][0]):
        got = dict(by_number[expected["decision"]])
        for key in ("realised_s", "travel_s"):
            got.pop(key)
        assert got == expected
    statuses = [o["status"] for o in written]
    assert metrics["outcomes"]["by_status"] == {s: statuses.count(s) for s in
                                               ("reached", "superseded", "arrived", "vanished",
                                                "unfinished")}
    # A vehicle decides again at its next junction while its target lies further on: most
    # decisions are superseded, each by the next; every vehicle's last one reaches its target,
    # unless the disturbed run removed or teleported the vehicle first (SUMO does not list a
    # vehicle TraCI removed as arrived: it vanishes).
    assert statuses.count("reached") > 20 and statuses.count("superseded") > 20
    removed = {o["vehicle"] for o in written if o["status"] == "vanished"
               and o["vehicle"] not in trace_teleports(trace, o["resolved_at"])}
    assert (statuses.count("vanished") > 0 and len(removed) > 0) == (kind == "disturbed")


def test_each_status_shows_in_the_trace_where_it_resolved(bayes_run):
    out, _, (trace, _, _, _) = bayes_run
    at = {time: (roads, arrived, teleports) for time, roads, arrived, teleports in trace}
    decisions = read_lines(out / "decisions.jsonl")
    decided = {(d["vehicle"], d["time"]) for d in decisions}
    for o in read_lines(out / "outcomes.jsonl"):
        roads, arrived, teleports = at[o["resolved_at"]]
        vehicle = o["vehicle"]
        if o["status"] == "reached":
            on_target = [t for t, r, _, _ in trace if o["decided_at"] < t < o["resolved_at"]
                         and edge_of(r.get(vehicle)) == o["target"]]
            assert on_target or vehicle in arrived, o
            assert vehicle in arrived or edge_of(roads.get(vehicle)) != o["target"], o
        elif o["status"] == "superseded":
            assert (vehicle, o["resolved_at"]) in decided, o
        elif o["status"] == "arrived":
            assert vehicle in arrived, o
        elif o["status"] == "vanished":  # a teleport began, or TraCI removed it
            assert vehicle in teleports or vehicle not in roads, o


def test_the_realised_times_add_up(bayes_run):
    out, _, (_, _, _, metrics) = bayes_run
    errors = []
    for o in read_lines(out / "outcomes.jsonl"):
        assert o["resolved_at"] >= o["decided_at"]
        assert o["realised_s"] == pytest.approx(o["resolved_at"] - o["decided_at"])
        if o["status"] == "reached":
            assert o["decided_at"] < o["left_at"] <= o["resolved_at"]
            assert o["travel_s"] == pytest.approx(o["resolved_at"] - o["left_at"])
            errors.append(o["travel_s"] - o["expected_s"])
    summary = metrics["outcomes"]["travel_minus_expected_s"]
    assert len(errors) > 20 and not math.isnan(summary["mean"])
    assert summary["mean"] == pytest.approx(sum(errors) / len(errors))
    absolute = sorted(abs(e) for e in errors)
    assert summary["abs"]["max"] == pytest.approx(absolute[-1])
    assert summary["abs"]["p50"] == pytest.approx(absolute[len(absolute) // 2])


def test_static_runs_have_no_outcomes(scenario, tmp_path):
    _, returned, _, metrics = traced_run(scenario, tmp_path, "static")
    assert returned == [] and metrics["outcomes"] is None
    assert not (tmp_path / "outcomes.jsonl").exists()
