#!/usr/bin/env python3
"""examples/sumo/edge_map.py on hand-made runs over tests/scripts/tiny.net.xml (E0 then E1; no
SUMO run), their vehroutes.xml as SUMO 1.15 writes it with exit times and --vehroute-output.
last-route (the driven route from its first edge, exit times padded with -1 for the edges not left
when the run ended). Run A, ended at 120 s: v1 departs at 0, leaves E0 at 60 and E1 at 110 (E0
60 s, E1 50 s); v2 departs at 10 and leaves E0 at 50 (40 s); v5 departs at 90, leaves E0 at 100
(10 s) and is still on E1 at the end (20 s); v6 departs at 115 and is still on E0 (5 s). So E0
115, E1 70. Run B: v1 E0 70 s, E1 90 s; v3 on X9, an edge the net lacks, 8 s (counted, not
drawn); v4 on E1 from 25 to 30 s. So E0 70, E1 95, X9 8. B - A: E0 -45, E1 +25, X9 +8; totals 185
and 173, -12. Without the run's end the edges the vehicles were on are left out. Then each bad
input: exit 2 and the file named."""
import importlib.util
import json
import os
import shutil
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
NET = os.path.join(HERE, "tiny.net.xml")


def check(condition, message):
    if not condition:
        sys.exit("FAILED: " + message)


def write_run(path, policy, vehicles, decisions=(), net=NET, end=None):
    """vehicles: (id, depart, last route's edges, its exit times)."""
    os.makedirs(path, exist_ok=True)
    with open(os.path.join(path, "metrics.json"), "w") as f:
        json.dump({"policy": policy, "coordination": "off", "end": end,
                   "provenance": {"net": net,
                                  "vehroutes": os.path.join(path, "vehroutes.xml")}}, f)
    with open(os.path.join(path, "vehroutes.xml"), "w") as f:
        f.write("<routes>\n")
        for name, depart, edges, exits in vehicles:
            f.write(f'  <vehicle id="{name}" depart="{depart}"><route edges="{edges}" '
                    f'exitTimes="{exits}"/></vehicle>\n')
        f.write("</routes>\n")
    with open(os.path.join(path, "decisions.jsonl"), "w") as f:
        for edge in decisions:
            f.write(json.dumps({"vehicle": "v", "edge": edge, "chosen": 0}) + "\n")


def edge_map(script, *args):
    return subprocess.run([sys.executable, script, *args], capture_output=True, text=True)


def expect_error(script, args, text, where):
    result = edge_map(script, *args)
    check(result.returncode == 2 and f"edge_map.py: {text}" in result.stderr,
          f"{where}: exit {result.returncode}, stderr {result.stderr!r}, want {text!r}")


def main():
    script, work = sys.argv[1], sys.argv[2]
    shutil.rmtree(work, ignore_errors=True)
    a, b = os.path.join(work, "a"), os.path.join(work, "b")
    write_run(a, "static", [("v1", 0, "E0 E1", "60.00 110.00"), ("v2", 10, "E0", "50.00"),
                            ("v5", 90, "E0 E1", "100.00 -1"), ("v6", 115, "E0 E1", "-1 -1")],
              end=120.0)
    write_run(b, "bayes", [("v1", 0, "E0 E1", "70 160"), ("v3", 5, "X9", "13"),
                           ("v4", 25, "E1", "30")], decisions=["E0", "E0", "E1"], end=200.0)
    out = os.path.join(work, "map.png")
    result = edge_map(script, "--out", out, a, b)
    check(result.returncode == 0, f"exit {result.returncode}: {result.stderr}")
    want = ["vehicle-seconds on the net's edges: static 185, bayes 173, bayes - static -12",
            "| edge | static s | bayes s | difference s |", "|---|---|---|---|",
            "| E0 | 115 | 70 | -45 |", "| E1 | 70 | 95 | +25 |", "| X9 | 0 | 8 | +8 |",
            f"map: {out}"]
    check(result.stdout.splitlines() == want, "output:\n" + result.stdout + "\nwant\n" +
          "\n".join(want))
    with open(out, "rb") as f:
        check(f.read(8) == b"\x89PNG\r\n\x1a\n", "the map is not a PNG")
    top = edge_map(script, "--out", out, "--top", "1", a, b).stdout.splitlines()
    check(top[3:] == ["| E0 | 115 | 70 | -45 |", f"map: {out}"], f"--top 1: {top}")
    module = load(script)
    without_end = module.vehicle_seconds(os.path.join(a, "vehroutes.xml"))
    check(without_end == {"E0": 110.0, "E1": 50.0}, f"without the run's end: {without_end}")
    # Bad input, each named.
    os.rename(os.path.join(b, "vehroutes.xml"), os.path.join(b, "away.xml"))
    expect_error(script, ["--out", out, a, b], f"{b}/vehroutes.xml is missing", "no routes")
    os.rename(os.path.join(b, "away.xml"), os.path.join(b, "vehroutes.xml"))
    other = os.path.join(work, "other.net.xml")
    with open(NET) as f:
        text = f.read()
    with open(other, "w") as f:
        f.write(text.replace('shape="100,0 150,0"', 'shape="100,0 150,9"'))
    write_run(os.path.join(work, "c"), "bayes", [("v1", 0, "E0", "1")], net=other)
    expect_error(script, ["--out", out, a, os.path.join(work, "c")],
                 f"the runs read different nets: {NET} and {other}", "different nets")
    with open(os.path.join(b, "decisions.jsonl"), "a") as f:
        f.write("{not json\n")
    expect_error(script, ["--out", out, a, b], f"{b}/decisions.jsonl:4: not a decision record",
                 "a bad decision line")
    write_run(os.path.join(work, "d"), "bayes", [("v1", 0, "E0", "soon")])
    expect_error(script, ["--out", out, a, os.path.join(work, "d")],
                 f"{work}/d/vehroutes.xml: vehicle v1's depart or exit times cannot be read",
                 "a bad exit time")
    untimed = os.path.join(work, "e")
    write_run(untimed, "bayes", [])
    with open(os.path.join(untimed, "vehroutes.xml"), "w") as f:
        f.write('<routes><vehicle id="v1" depart="0"><route edges="E0"/></vehicle></routes>\n')
    expect_error(script, ["--out", out, a, untimed],
                 f"{untimed}/vehroutes.xml: none of its 1 vehicles has exit times", "no exit times")
    expect_error(script, ["--out", out, a, os.path.join(work, "none")],
                 f"cannot read {work}/none/metrics.json", "no such run")
    colour_scale(module)
    print("edge_map: ok")


def load(script):
    spec = importlib.util.spec_from_file_location("edge_map", script)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def colour_scale(module):
    """The colour scale ends at the 95th percentile of the non-zero |differences|: of 1..100 s (in
    either sign) at 96, the sorted list's 96th; of five, at the largest; never below 1."""
    hundred = [(-1) ** d * d for d in range(1, 101)] + [0.0] * 50
    checks = [(hundred, 96), ([3, -5, 1, 2, 4], 5), ([0.2, -0.1], 1.0), ([], 1.0), ([0, 0], 1.0)]
    for values, want in checks:
        got = module.colour_limit(values)
        check(got == want, f"colour_limit({values[:6]}...) = {got}, want {want}")


if __name__ == "__main__":
    main()
