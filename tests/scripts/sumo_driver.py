#!/usr/bin/env python3
"""dynroute-sumo end to end in SUMO. On the generated Manhattan (no data files): every controlled
vehicle arrives, SUMO took every route, decisions were made with rationales naming candidates,
two runs with the same seed write identical metrics.json (outside "timing" and "provenance", which
names the commit, SUMO's version and the command) and decisions.jsonl, the timing's parts add up
and each decision's own latency lies inside its step's update, libtraci gives what libsumo gives, the sumo-rerouting mode equips exactly the controlled vehicles,
and `compare` prints the modes and writes a PNG, and with --map the edge map of the two runs
(from the vehroutes.xml SUMO wrote) with their totals; --request rewrites the drawn share of the demand;
SUMO killed mid-run (libtraci) ends the run with exit 3, a message saying so and the metrics
gathered so far, marked "complete": false. On Grid 4x4 (../shared; skipped without it, failed
under CI=true): all controlled vehicles arrive, every decision's route was applied and none
refused, and a second run gives the same metrics.json and decisions.jsonl (libtraci against
libsumo is Manhattan's comparison: on Grid 4x4 its TCP round trips took 150 s).
Every navigated run's outcomes.jsonl has one line per decision, each resolved (the vehicles all
arrive), counted as metrics.json's "outcomes" says.

    sumo_driver.py SIM OUT_DIR SHARED_DIR [--sanitized]

--sanitized (the sanitizer pass): the runs that only repeat what the first pass compared (the
modes without a navigator, Grid 4x4's second run) are left out.
"""
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
import xml.etree.ElementTree as ET


def run(sim, *args):
    result = subprocess.run([sim, *args], capture_output=True, text=True)
    if result.returncode != 0:
        sys.exit(f"{' '.join(args)}: exit {result.returncode}\n{result.stdout}\n{result.stderr}")
    return result.stdout


def load(out):
    with open(os.path.join(out, "metrics.json")) as f:
        metrics = json.load(f)
    with open(os.path.join(out, "decisions.jsonl")) as f:
        decisions = f.read()
    timing = metrics.pop("timing")
    provenance = metrics.pop("provenance")  # the command differs between the compared runs
    check(provenance["sumo_version"].startswith("SUMO ") and provenance["dynroute_commit"],
          f"{out}: metrics.json's provenance {provenance}")
    return metrics, decisions, timing


def check(condition, message):
    if not condition:
        sys.exit("FAILED: " + message)


def check_outcomes(out, metrics, decisions, where):
    with open(os.path.join(out, "outcomes.jsonl")) as f:
        outcomes = [json.loads(line) for line in f]
    numbers = sorted(o["decision"] for o in outcomes)
    check(numbers == list(range(len(decisions.splitlines()))),
          f"{where}: outcomes.jsonl does not hold each decision once")
    statuses = [o["status"] for o in outcomes]
    check(statuses.count("unfinished") == 0, f"{where}: decisions unresolved though all arrived")
    check(metrics["outcomes"]["by_status"] == {s: statuses.count(s) for s in metrics["outcomes"][
        "by_status"]}, f"{where}: metrics.json's outcomes disagree with outcomes.jsonl")
    resolved = statuses.count("reached") + statuses.count("superseded")
    check(statuses.count("reached") > 0 and resolved > 0.9 * len(statuses),
          f"{where}: few decisions reached their targets: {metrics['outcomes']['by_status']}")


def check_navigated(metrics, decisions, where):
    controlled = metrics["groups"]["controlled"]
    check(controlled["count"] > 0, f"{where}: no controlled vehicles")
    check(controlled["arrived"] == controlled["count"],
          f"{where}: {controlled['arrived']} of {controlled['count']} controlled vehicles arrived")
    check(metrics["complete"], f"{where}: the run did not complete")
    check(metrics["decisions"]["count"] > 0, f"{where}: no decisions")
    check(set(metrics["decisions"]["left_out"]) == {"saturated", "looping", "turning"},
          f"{where}: decisions.left_out is {metrics['decisions'].get('left_out')}")
    check(metrics["decisions"]["refused"] == 0,
          f"{where}: SUMO refused {metrics['decisions']['refused']} routes")
    # Every decision's route reached SUMO and was taken (none held back as unroutable).
    check(metrics["decisions"]["applied"] == metrics["decisions"]["count"],
          f"{where}: {metrics['decisions']['applied']} of {metrics['decisions']['count']} "
          "decisions applied")
    lines = [json.loads(line) for line in decisions.splitlines()]
    check(len(lines) == metrics["decisions"]["count"], f"{where}: decisions.jsonl has {len(lines)} lines")
    check(all(d["applied"] for d in lines), f"{where}: a decision in decisions.jsonl not applied")
    for d in lines:
        names = all(f"path{i + 1}" in d["rationale"] for i in range(len(d["candidates"])))
        check(len(d["candidates"]) >= 2 and names,
              f"{where}: a decision whose rationale does not name its candidates: {d}")


def manhattan(sim, out):
    first, again, traci = (os.path.join(out, name) for name in ("bayes", "bayes-again", "traci"))
    common = ["--scenario", "manhattan", "--policy", "bayes", "--seed", "3", "--coordination", "on"]
    run(sim, *common, "--out", first)
    run(sim, *common, "--threads", "2", "--out", again)
    run(sim, *common, "--traci", "--out", traci)
    m1, d1, t1 = load(first)
    m2, d2, _ = load(again)
    m3, d3, t3 = load(traci)
    check_navigated(m1, d1, "manhattan")
    check_outcomes(first, m1, d1, "manhattan")
    check(m1 == m2 and d1 == d2, "manhattan: two runs (1 and 2 threads) differ outside timing")
    check(m1 == m3 and d1 == d3, "manhattan: libtraci and libsumo differ")
    outcomes = [open(os.path.join(d, "outcomes.jsonl")).read() for d in (first, again, traci)]
    check(outcomes[0] == outcomes[1] == outcomes[2],
          "manhattan: outcomes.jsonl differs between the runs (threads, libtraci)")
    check(t1["backend"] == "libsumo" and t3["backend"] == "libtraci", "backends not as asked")
    # The wall time's parts: SUMO's steps, the adapter's edge reads, the navigator's updates.
    parts = t1["sumo_steps_s"] + t1["observe_s"] + t1["navigator_s"]
    check(t1["observe_s"] > 0 and t1["navigator_step_us"]["max"] > 0 and parts <= t1["wall_s"]
          and 0 < t1["record_s"] < t1["navigator_s"],
          f"manhattan: timing parts do not add up: {t1}")
    # Each decision's own time lies inside its step's update.
    latency, step = t1["latency_us"], t1["navigator_step_us"]
    check(0 < latency["p50"] <= latency["max"] <= step["max"],
          f"manhattan: decision latency not inside the updates: {latency} against {step}")
    check(os.path.getsize(os.path.join(first, "tripinfo.xml")) > 0, "no tripinfo.xml")
    if SANITIZED:
        print(f"manhattan: {m1['decisions']['count']} decisions; repeatable, libtraci = libsumo")
        return
    rerouting = os.path.join(out, "sumo-rerouting")
    run(sim, "--scenario", "manhattan", "--policy", "sumo-rerouting", "--seed", "3", "--out", rerouting)
    mr, _, _ = load(rerouting)
    check(mr["groups"]["uncontrolled"]["reroutes"] == load_static_reroutes(sim, out),
          "sumo-rerouting rerouted vehicles outside the controlled group")
    check(mr["groups"]["controlled"]["reroutes"] > 0, "sumo-rerouting: the device never rerouted")
    chart = os.path.join(out, "chart.png")
    table = run(sim, "compare", rerouting, first, "--chart", chart)
    check("sumo-rerouting" in table and "bayes+coord" in table and "time loss" in table,
          "compare: table lacks the modes:\n" + table)
    with open(chart, "rb") as f:
        check(f.read(8) == b"\x89PNG\r\n\x1a\n", "compare: the chart is not a PNG")
    check("Why (bayes+coord" in table, "compare: no sample rationales:\n" + table)
    edge_map(sim, rerouting, first, out)
    print(f"manhattan: {m1['decisions']['count']} decisions; repeatable, libtraci = libsumo")


def trip_seconds(run):
    """The vehicles' time in the net by SUMO's tripinfo.xml: the sum of their durations (every
    vehicle of these runs arrives)."""
    trips = ET.parse(os.path.join(run, "tripinfo.xml")).getroot().iter("tripinfo")
    return sum(float(t.get("duration")) for t in trips)


def edge_map(sim, first, last, out):
    """compare --map on two real runs: the map is a PNG; each run's total vehicle-seconds (from
    the vehroutes.xml SUMO wrote) is its vehicles' time in tripinfo.xml; each listed edge's
    difference is its two figures' and the list runs from the largest difference down."""
    path = os.path.join(out, "map.png")
    table = run(sim, "compare", first, last, "--chart", os.path.join(out, "chart.png"),
                "--map", path)
    with open(path, "rb") as f:
        check(f.read(8) == b"\x89PNG\r\n\x1a\n", "compare --map: the map is not a PNG")
    totals = re.search(r"vehicle-seconds on the net's edges: sumo-rerouting (\d+), "
                       r"bayes\+coord (\d+)", table)
    check(totals is not None and abs(int(totals[1]) - trip_seconds(first)) <= 1
          and abs(int(totals[2]) - trip_seconds(last)) <= 1,
          f"compare --map: want the totals {trip_seconds(first):.0f} and "
          f"{trip_seconds(last):.0f} (tripinfo.xml) in\n{table}")
    rows = [line.split("|")[1:5] for line in table.split("| edge |")[1].splitlines()[2:]
            if line.startswith("| ")]
    check(len(rows) == 10, f"compare --map: {len(rows)} edges listed, not 10:\n{table}")
    diffs = [float(d) for _, _, _, d in rows]
    check(all(abs(float(b) - float(a) - d) <= 1 for (_, a, b, _), d in zip(rows, diffs))
          and diffs[0] != 0 and [abs(d) for d in diffs] == sorted(map(abs, diffs), reverse=True),
          f"compare --map: the listed differences:\n{table}")


def load_static_reroutes(sim, out):
    # Trips get a routing device for their first route: the static run's reroute counts are the
    # baseline the uncontrolled vehicles keep under sumo-rerouting.
    static = os.path.join(out, "static")
    run(sim, "--scenario", "manhattan", "--policy", "static", "--seed", "3", "--out", static)
    return load(static)[0]["groups"]["uncontrolled"]["reroutes"]


def trip_ends(tripinfo):
    # {id: (departure edge, arrival edge)} from SUMO's tripinfo (lane ids are EDGE_INDEX).
    ends = {}
    for t in ET.parse(tripinfo).getroot().iter("tripinfo"):
        ends[t.get("id")] = (t.get("departLane").rsplit("_", 1)[0], t.get("arrivalLane").rsplit("_", 1)[0])
    return ends


def request(sim, out):
    # --request: round(0.1 * 150) = 15 vehicles drawn with the seed travel A0B0 -> E3D3 in every
    # mode, are the controlled vehicles at penetration 0, and form their own group.
    wanted = ("A0B0", "E3D3")
    runs = {}
    for policy in ("static", "bayes"):
        target = os.path.join(out, "request-" + policy)
        run(sim, "--scenario", "manhattan", "--policy", policy, "--seed", "5", "--penetration", "0",
            "--request", "A0B0:E3D3:0.1", "--coordination", "on", "--out", target)
        metrics, decisions, _ = load(target)
        ends = trip_ends(os.path.join(target, "tripinfo.xml"))
        runs[policy] = {v for v, e in ends.items() if e == wanted}
        requested = metrics["groups"]["requested"]
        check(requested["count"] == 15 and requested["arrived"] == 15,
              f"request/{policy}: requested group {requested}")
        check(metrics["groups"]["controlled"] == requested,
              f"request/{policy}: at penetration 0 the controlled are the requested vehicles")
        check(len(runs[policy]) >= 15, f"request/{policy}: {len(runs[policy])} trips A0B0 -> E3D3")
        if policy == "bayes":
            check_navigated(metrics, decisions, "request/bayes")
    check(runs["static"] == runs["bayes"], "request: the modes requested different vehicles")
    for bad, says in (("A0B0:NOPE:0.1", "the net has no edge 'NOPE'"),
                      ("A0B0:E3D3:1.5", "share '1.5' is not a number in (0, 1]"),
                      ("A0B0-E3D3", "expected FROM_EDGE:TO_EDGE:SHARE")):
        result = subprocess.run([sim, "--scenario", "manhattan", "--request", bad, "--out",
                                 os.path.join(out, "request-bad")], capture_output=True, text=True)
        check(result.returncode == 2 and says in result.stderr,
              f"--request {bad}: exit {result.returncode}, {result.stderr!r}")
    print("request: 15 requested vehicles, the same in both modes, all arrived")


def grid(sim, out, shared):
    cfg = os.path.join(shared, "data", "resco", "grid4x4", "grid4x4.sumocfg")
    if not os.path.exists(cfg):
        if os.environ.get("CI") == "true":
            sys.exit(f"FAILED: CI=true but the shared data is missing: {cfg}")
        print(f"SKIPPED: Grid 4x4 needs the shared data sets ({cfg})")
        return
    first, again = (os.path.join(out, name) for name in ("grid4x4", "grid4x4-again"))
    common = ["--sumocfg", cfg, "--policy", "bayes"]
    run(sim, *common, "--out", first)
    if SANITIZED:
        metrics, decisions, _ = load(first)
        check_navigated(metrics, decisions, "grid4x4")
        check_outcomes(first, metrics, decisions, "grid4x4")
        print(f"grid4x4: {metrics['decisions']['count']} decisions, all controlled vehicles arrived")
        return
    run(sim, *common, "--out", again)
    metrics, decisions, _ = load(first)
    m2, d2, _ = load(again)
    check_navigated(metrics, decisions, "grid4x4")
    check_outcomes(first, metrics, decisions, "grid4x4")
    check(metrics == m2 and decisions == d2, "grid4x4: two runs with the same seed differ")
    print(f"grid4x4: {metrics['decisions']['count']} decisions, all controlled vehicles arrived, "
          "the same with a second run")


def sumo_server(target):
    """The SUMO process that dynroute-sumo --traci --out target started. libtraci detaches it
    (its parent is init), so it is found by its command line: --remote-port and target's path."""
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            with open(f"/proc/{pid}/cmdline", "rb") as f:
                args = f.read().split(b"\0")
        except OSError:
            continue
        if b"--remote-port" in args and any(target.encode() in a for a in args):
            return int(pid)
    return None


def killed_sumo(sim, out):
    target = os.path.join(out, "killed")
    log_path = os.path.join(out, "killed.stderr")
    with open(log_path, "w") as log:
        driver = subprocess.Popen([sim, "--scenario", "manhattan", "--policy", "bayes", "--traci",
                                   "--seed", "2", "--out", target],
                                  stdout=subprocess.DEVNULL, stderr=log)
        # Kill SUMO once the run is under way: after the first progress line (10 % or more).
        deadline = time.monotonic() + 120
        server = None
        while server is None and time.monotonic() < deadline and driver.poll() is None:
            time.sleep(0.05)
            with open(log_path) as f:
                if " 10 %" in f.read():
                    server = sumo_server(target)
        check(server is not None, "killed: no running SUMO server found for dynroute-sumo --traci")
        os.kill(server, signal.SIGKILL)
        driver.wait(timeout=120)
    with open(log_path) as f:
        stderr = f.read()
    check(driver.returncode == 3, f"killed: exit {driver.returncode}, expected 3\n{stderr}")
    check("metrics so far written" in stderr, f"killed: no clear message: {stderr}")
    stopped = re.search(r"the run stopped at (\d+) s on an error of SUMO", stderr)
    check(stopped is not None and float(stopped.group(1)) < 900,
          f"killed: not stopped mid-run (the demand departs until 150 s, all arrive by ~400 s): "
          f"{stderr}")
    metrics, decisions, _ = load(target)
    check(metrics["complete"] is False, "killed: metrics.json not marked incomplete")
    everyone = metrics["groups"]["all"]
    with open(os.path.join(target, "tripinfo.xml")) as f:
        written = f.read().count("<tripinfo ")
    check(0 < everyone["arrived"] < everyone["count"] and everyone["arrived"] <= written,
          f"killed: {everyone['arrived']} of {everyone['count']} arrived, {written} trips written")
    check(0 < len(decisions.splitlines()) == metrics["decisions"]["count"],
          "killed: no decisions, or decisions.jsonl disagrees with metrics.json")
    print(f"killed: exit 3 ({stderr.strip().splitlines()[-1]}), "
          f"{metrics['decisions']['count']} decisions written, complete false")


SANITIZED = "--sanitized" in sys.argv[4:]


def main():
    sim, out, shared = sys.argv[1:4]
    shutil.rmtree(out, ignore_errors=True)
    os.makedirs(out)
    manhattan(sim, out)
    killed_sumo(sim, out)
    request(sim, out)
    grid(sim, out, shared)


if __name__ == "__main__":
    main()
