#!/usr/bin/env python3
"""dynroute-sumo on scenarios written in each of SUMO's styles: every run ends (exit 0, "complete":
true) with no vehicle released, in the static, sumo-rerouting, bayes and bayes-with-coordination
modes. One tiny generated net (3 x 3 junctions, traffic lights) and, per case, a configuration:

  root          <sumoConfiguration> root, a route list with blanks after its commas, begin/end set
  additional    vTypes in <add>, <additional> and <routes> roots, a <vTypeDistribution>
  demand        flows, trips with via, vehicles with embedded routes, fromJunction/toJunction trips
  mixed         a bus with stops and a walking person beside the cars, all files gzipped,
                --step-length 0.5, no begin or end in the configuration

In every case controlled cars exist and decisions are made; in "mixed" the bus is never controlled
(no decision names it) and keeps its stops. The first case runs with libtraci too, and once more in bayes with SUMO changing the controlled
cars' routes and positions itself: its rerouting device on every vehicle every 10 s, a rerouter
sending cars entering A0B0 elsewhere, and teleports after 2 s of waiting; the run still ends with
no vehicle released, and the teleports are counted, each with its cause from SUMO's warnings
(written to the --error-log passed to SUMO). The keep-turn rule leaves alternatives out in SUMO's
runs when every edge counts as queued, and none when it is off.

    sumo_scenarios.py SIM OUT_DIR
"""
import gzip
import json
import os
import re
import shutil
import subprocess
import sys

EXPECTED = {"root": 60, "additional": 40, "demand": 34, "mixed": 31}  # vehicles (the person walks)
MODES = [("static", []), ("sumo-rerouting", []), ("bayes", []),
         ("bayes-coord", ["--policy", "bayes", "--coordination", "on"])]


def fail(message):
    sys.exit("FAILED: " + message)


def write(path, text, gz=False):
    if gz:
        with gzip.open(path, "wt") as f:
            f.write(text)
    else:
        with open(path, "w") as f:
            f.write(text)


def make_net(out):
    net = os.path.join(out, "grid.net.xml")
    subprocess.run(["netgenerate", "--grid", "--grid.number", "3", "--grid.length", "200",
                    "-L", "2", "--default-junction-type", "traffic_light", "--no-turnarounds",
                    "true", "-o", net], check=True, capture_output=True)
    return net


def trips(first, count, step, **attrs):
    """Car trips corner to corner, alternating directions."""
    ends = [("A0B0", "B2C2"), ("C2B2", "B0A0"), ("A2A1", "C0C1"), ("C1C2", "A1A0")]
    extra = "".join(f' {k}="{v}"' for k, v in attrs.items())
    lines = []
    for i in range(count):
        src, dst = ends[i % len(ends)]
        lines.append(f'  <trip id="{first}{i}" depart="{i * step}" from="{src}" to="{dst}"{extra}/>')
    return "\n".join(lines)


def sorted_by_depart(text):
    """SUMO ignores a vehicle listed after a later one: the lines in departure order."""
    lines = [line for line in text.split("\n") if line.strip()]
    return "\n".join(sorted(lines, key=lambda line: float(re.search(r'(?:depart|begin)="([0-9.]+)"',
                                                                     line).group(1))))


def config(root, net, routes, additional="", extra=""):
    files = f'<net-file value="{net}"/><route-files value="{routes}"/>'
    if additional:
        files += f'<additional-files value="{additional}"/>'
    return (f"<{root}>\n  <input>{files}</input>\n{extra}\n</{root}>\n")


def case_root(out, net):
    write(os.path.join(out, "a.rou.xml"), "<routes>\n" + trips("a", 30, 2) + "\n</routes>\n")
    write(os.path.join(out, "b.rou.xml"), "<routes>\n" + trips("b", 30, 2) + "\n</routes>\n")
    cfg = os.path.join(out, "root.sumocfg")
    write(cfg, config("sumoConfiguration", net, "a.rou.xml, b.rou.xml",
                      extra='  <time><begin value="0"/><end value="200"/></time>'))
    return cfg


def case_additional(out, net):
    write(os.path.join(out, "types1.add.xml"),
          '<add>\n  <vType id="slow" maxSpeed="10"/>\n</add>\n')
    write(os.path.join(out, "types2.add.xml"),
          '<additional>\n  <vType id="fast" maxSpeed="20"/>\n</additional>\n')
    write(os.path.join(out, "types3.rou.xml"),
          '<routes>\n  <vTypeDistribution id="mix">\n    <vType id="m1" probability="0.5"/>\n'
          '    <vType id="m2" probability="0.5" speedFactor="0.8"/>\n  </vTypeDistribution>\n'
          '</routes>\n')
    demand = (trips("s", 10, 3, type="slow") + "\n" + trips("f", 10, 3, type="fast") + "\n" +
              trips("m", 20, 2, type="mix"))
    write(os.path.join(out, "typed.rou.xml"),
          "<routes>\n" + sorted_by_depart(demand) + "\n</routes>\n")
    cfg = os.path.join(out, "additional.sumocfg")
    write(cfg, config("configuration", net, "typed.rou.xml",
                      "types1.add.xml,types2.add.xml,types3.rou.xml"))
    return cfg


def case_demand(out, net):
    demand = "\n".join([
        '  <flow id="fl" begin="0" end="100" number="20" from="A0B0" to="B2C2"/>',
        trips("v", 10, 5, via="B1C1"),
        '  <vehicle id="e0" depart="3"><route edges="A0B0 B0C0 C0C1 C1C2"/></vehicle>',
        '  <vehicle id="e1" depart="9"><route edges="C2B2 B2A2 A2A1 A1A0"/></vehicle>',
        '  <trip id="j0" depart="4" fromJunction="A0" toJunction="C2"/>',
        '  <trip id="j1" depart="8" fromJunction="C0" toJunction="A2"/>',
    ])
    write(os.path.join(out, "demand.rou.xml"),
          "<routes>\n" + sorted_by_depart(demand) + "\n</routes>\n")
    cfg = os.path.join(out, "demand.sumocfg")
    write(cfg, config("configuration", net, "demand.rou.xml",
                      extra='  <processing><junction-taz value="true"/></processing>'))
    return cfg


def case_mixed(out, net):
    write(os.path.join(out, "stops.add.xml.gz"),
          '<additional>\n  <busStop id="s1" lane="B0C0_0" startPos="60" endPos="90"/>\n'
          '</additional>\n', gz=True)
    demand = "\n".join([
        '  <vType id="bus" vClass="bus"/>',
        '  <vehicle id="bus0" type="bus" depart="0"><route edges="A0B0 B0C0 C0C1 C1C2"/>'
        '<stop busStop="s1" duration="20"/></vehicle>',
        '  <person id="p0" depart="0"><walk edges="A0B0 B0C0"/></person>',
        trips("c", 30, 2),
    ])
    write(os.path.join(out, "mixed.rou.xml.gz"), "<routes>\n" + demand + "\n</routes>\n", gz=True)
    cfg = os.path.join(out, "mixed.sumocfg")
    write(cfg, config("configuration", net, "mixed.rou.xml.gz", "stops.add.xml.gz",
                      extra='  <time><step-length value="0.5"/></time>'))
    return cfg


def run(sim, cfg, out, mode, options, traci=False):
    argv = [sim, "--sumocfg", cfg, "--penetration", "1", "--seed", "1", "--out", out]
    argv += options if options else ["--policy", mode]
    if traci:
        argv.append("--traci")
    result = subprocess.run(argv, capture_output=True, text=True, timeout=120)
    where = f"{os.path.basename(cfg)} {mode}{' (libtraci)' if traci else ''}"
    if result.returncode != 0:
        fail(f"{where}: exit {result.returncode}\n{result.stdout}\n{result.stderr}")
    with open(os.path.join(out, "metrics.json")) as f:
        metrics = json.load(f)
    if not metrics["complete"]:
        fail(f"{where}: not complete")
    released = sum(metrics["released"]["by_cause"].values())
    if released:
        fail(f"{where}: released {metrics['released']}")
    controlled = metrics["groups"]["controlled"]
    if controlled["count"] == 0 or controlled["arrived"] != controlled["count"]:
        fail(f"{where}: {controlled['arrived']} of {controlled['count']} controlled cars arrived")
    if mode.startswith("bayes") and metrics["decisions"]["count"] == 0:
        fail(f"{where}: no decisions")
    with open(os.path.join(out, "decisions.jsonl")) as f:
        decided = {json.loads(line)["vehicle"] for line in f}
    return metrics, decided


def main():
    sim, out = sys.argv[1:3]
    shutil.rmtree(out, ignore_errors=True)
    os.makedirs(out)
    net = make_net(out)
    cases = [case_root(out, net), case_additional(out, net), case_demand(out, net),
             case_mixed(out, net)]
    for cfg in cases:
        name = os.path.splitext(os.path.basename(cfg))[0]
        for mode, options in MODES:
            metrics, decided = run(sim, cfg, os.path.join(out, name, mode), mode, options)
            if name == "mixed" and "bus0" in decided:
                fail("mixed: the bus was routed by the navigator")
        count = metrics["groups"]["all"]["count"]
        if count != EXPECTED[name]:
            fail(f"{name}: {count} vehicles counted, {EXPECTED[name]} in the demand")
        print(f"{name}: {count} vehicles, every mode complete")
    run(sim, cases[0], os.path.join(out, "root", "traci"), "bayes", [], traci=True)
    print("root: libtraci complete too")
    sumo_changes_routes(sim, out, cases[0])
    lane_rule(sim, out, cases[0])


def lane_rule(sim, out, cfg):
    """The keep-turn rule reaches SUMO's runs: with every edge counted as queued some alternatives
    need a lane change and are left out; with the rule off none is."""
    if not os.path.exists(os.path.join(out, "root", "bayes", "sumo-warnings.log")):
        fail("root bayes: no DIR/sumo-warnings.log")
    left_out = {}
    for occupancy in ("0.001", "0"):
        metrics, _ = run(sim, cfg, os.path.join(out, "root", "keep-turn-" + occupancy), "bayes",
                         ["--policy", "bayes", "--keep-turn-occupancy", occupancy])
        left_out[occupancy] = metrics["decisions"]["left_out"]["turning"]
    if left_out["0.001"] == 0 or left_out["0"] != 0:
        fail(f"keep-turn: alternatives left out for a lane change {left_out} (occupancy: count)")
    print(f"keep-turn: {left_out['0.001']} alternatives left out when every edge is queued, "
          "none with the rule off")


def sumo_changes_routes(sim, out, cfg):
    rerouter = os.path.join(out, "rerouter.add.xml")
    write(rerouter, '<additional>\n  <rerouter id="r" edges="A0B0">\n'
          '    <interval begin="0" end="1000"><destProbReroute id="C1C2"/></interval>\n'
          '  </rerouter>\n</additional>\n')
    args = ["--sumo-arg=--device.rerouting.probability", "--sumo-arg=1",
            "--sumo-arg=--device.rerouting.period", "--sumo-arg=10",
            "--sumo-arg=--time-to-teleport", "--sumo-arg=2",
            "--sumo-arg=--additional-files", "--sumo-arg=" + rerouter,
            "--sumo-arg=--error-log=" + os.path.join(out, "warnings-here.log")]
    metrics, _ = run(sim, cfg, os.path.join(out, "root", "sumo-changes"), "bayes",
                     ["--policy", "bayes", *args])
    with open(os.path.join(out, "root", "bayes", "metrics.json")) as f:
        plain = json.load(f)["groups"]["controlled"]["reroutes"]  # the navigator's own
    teleports = metrics["groups"]["controlled"]["teleports"]
    reroutes = metrics["groups"]["controlled"]["reroutes"]
    if teleports == 0 or reroutes <= plain:
        fail(f"sumo-changes: SUMO did not interfere ({teleports} teleports, {reroutes} reroutes "
             f"against {plain} without it)")
    if not os.path.exists(os.path.join(out, "warnings-here.log")) or os.path.exists(
            os.path.join(out, "root", "sumo-changes", "sumo-warnings.log")):
        fail("sumo-changes: SUMO's warnings did not go to the --error-log given")
    for group, g in metrics["groups"].items():  # SUMO's warnings give each teleport its cause
        causes = g["teleports_by_cause"]
        if sum(causes.values()) != g["teleports"] or causes["other"] != 0:
            fail(f"sumo-changes: {group}'s {g['teleports']} teleports have the causes {causes}")
    print(f"sumo-changes: {teleports} teleports, {reroutes} reroutes ({plain} without SUMO's), "
          "complete, none released")


if __name__ == "__main__":
    main()
