#!/usr/bin/env python3
"""examples/sumo/reproduce.py's report on hand-made runs (no SUMO). The room-for-routing table:
which vehicles count as offered a close alternative, their share of the device's time loss, the
cut -15 % needs and bayes on them, each against figures worked out by hand; a network whose runs
lack a file loses its row, and with no row left the table is left out. The Table 3 verdict: the
change against the device, arrivals stated for both groups, and a verdict missed where fewer
vehicles arrived than under the device, however large the gain.

    reproduce_report.py REPRODUCE_PY WORK_DIR
"""
import importlib.util
import json
import os
import shutil
import sys

SEEDS = [1, 2]


def check(condition, message):
    if not condition:
        sys.exit("FAILED: " + message)


def write_run(path, trips, controlled=None, decisions=None):
    """A run directory: tripinfo.xml with these (time loss, arrived) trips, metrics.json's
    controlled group (count, arrived, total time loss of those arrived) and decisions.jsonl
    (vehicle, candidates' expected times in the order given)."""
    os.makedirs(path, exist_ok=True)
    with open(os.path.join(path, "tripinfo.xml"), "w") as f:
        f.write("<tripinfos>\n")
        for vehicle, (loss, arrived) in trips.items():
            arrival = "100.00" if arrived else "-1.00"  # unfinished: as write-unfinished lists it
            f.write(f'  <tripinfo id="{vehicle}" arrival="{arrival}" timeLoss="{loss}"/>\n')
        f.write("</tripinfos>\n")
    if controlled:
        count, arrived, total = controlled
        with open(os.path.join(path, "metrics.json"), "w") as f:
            json.dump({"groups": {"controlled": {"count": count, "arrived": arrived,
                                                 "time_loss": total / arrived}}}, f)
    with open(os.path.join(path, "decisions.jsonl"), "w") as f:
        for vehicle, times in decisions or []:
            candidates = [{"expected_time": t} for t in times]
            f.write(json.dumps({"vehicle": vehicle, "candidates": candidates}) + "\n")


def arrived(**losses):
    return {vehicle: (loss, True) for vehicle, loss in losses.items()}


def cologne3(root):
    """Two seeds, worked out by hand.
    Seed 1, bayes's decisions: a is close in its first decision only ([10, 12]: 12 <= 1.25 x 10);
    h's candidates come unsorted ([13, 10]: not close); i's second best is 12 with a worse third
    (close); j has two close decisions (counts once); b (13) and k (12.6) are just above 12.5; c had
    one candidate; e is close but never arrived under the device; m is close but missing from
    bayes's tripinfo; n is controlled and never decided; d is uncontrolled.
    Device: controlled a b c e h i j k m n (10), e unfinished; arrived time loss 300 s.
    Seed 2: a again (the same id in another seed counts again), close at exactly 1.25 x; g is not.
    Close: a e i j m + a = 6 of 12 controlled. Summed (arrived under the device and in bayes's
    tripinfo): a i j and a: device 20 + 30 + 40 + 40 = 130 s of 300 + 60 = 360 s (36 %); -15 % of
    360 s is 54 s, 42 % of 130 s; bayes gave them 15 + 20 + 35 + 44 = 114 s, -12 %."""
    decisions = [("a", [10, 12]), ("a", [20, 40]), ("h", [13, 10]), ("i", [10, 30, 12]),
                 ("j", [10, 11]), ("j", [10, 12]), ("b", [10, 13]), ("k", [10, 12.6]),
                 ("c", [10]), ("e", [10, 11]), ("m", [11, 10])]
    write_run(os.path.join(root, "bayes-s1"),
              arrived(a=15, b=30, c=50, e=7, h=10, i=20, j=35, k=5, n=100, d=90),
              controlled=(10, 10, 262), decisions=decisions)  # bayes's own: not the measure
    device = arrived(a=20, b=30, c=50, h=10, i=30, j=40, k=5, m=15, n=100, d=100)
    device["e"] = (999, False)
    write_run(os.path.join(root, "sumo-rerouting-s1"), device, controlled=(10, 9, 300))
    write_run(os.path.join(root, "bayes-s2"), arrived(a=44, g=10), controlled=(2, 2, 54),
              decisions=[("a", [12.5, 10]), ("g", [1, 2])])
    write_run(os.path.join(root, "sumo-rerouting-s2"), arrived(a=40, g=20),
              controlled=(2, 2, 60))
    return "| Cologne3 | 12 | 6 (50 %) | 36 % | 42 % | -12 % |"


def grid4x4(root):
    """Nobody offered a close alternative: the row says so, with no cut and no comparison."""
    for seed in SEEDS:
        write_run(os.path.join(root, f"bayes-s{seed}"), arrived(x=5),
                  decisions=[("x", [10, 20])])
        write_run(os.path.join(root, f"sumo-rerouting-s{seed}"), arrived(x=5),
                  controlled=(1, 1, 5))
    return "| Grid 4x4 | 2 | 0 (0 %) | 0 % | - | - |"


def main():
    spec = importlib.util.spec_from_file_location("reproduce", sys.argv[1])
    reproduce = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(reproduce)
    work = sys.argv[2]
    shutil.rmtree(work, ignore_errors=True)
    nets = {"Cologne3": cologne3, "Grid 4x4": grid4x4}
    jobs, want = [], {}
    for name, make in nets.items():
        root = os.path.join(work, name.replace(" ", ""))
        want[name] = make(root)
        for mode in ("bayes", "sumo-rerouting"):
            for seed in SEEDS:
                jobs.append({"key": ("3", name, mode, seed, None),
                             "out": os.path.join(root, f"{mode}-s{seed}")})
    rows = lambda: reproduce.headroom_lines(jobs, SEEDS)[2:]
    got = rows()
    # NETWORKS' order: Grid 4x4 before Cologne3.
    check(got == [want["Grid 4x4"], want["Cologne3"]],
          "table rows:\n" + "\n".join(got) + "\nwant\n" + want["Grid 4x4"] + "\n" + want["Cologne3"])
    # Any file of any run missing: that network's row goes, the other stays.
    for run, name in (("bayes-s1", "decisions.jsonl"), ("bayes-s2", "tripinfo.xml"),
                      ("sumo-rerouting-s2", "metrics.json"), ("sumo-rerouting-s1", "tripinfo.xml")):
        path = os.path.join(work, "Cologne3", run, name)
        os.rename(path, path + ".away")
        check(rows() == [want["Grid 4x4"]], f"without {run}/{name}: rows {rows()}")
        os.rename(path + ".away", path)
    for seed in SEEDS:
        os.remove(os.path.join(work, "Grid4x4", f"bayes-s{seed}", "decisions.jsonl"))
        os.remove(os.path.join(work, "Cologne3", f"bayes-s{seed}", "decisions.jsonl"))
    check(reproduce.headroom_lines(jobs, SEEDS) == [], "no rows left: the table must go")
    verdicts(reproduce)
    evaluation(reproduce)
    coordination(reproduce)
    overhead(reproduce)
    maps(reproduce, os.path.join(work, "maps"))
    notes(reproduce, work)
    print("reproduce_report: ok")


def notes(reproduce, work):
    """The wall times noted by each invocation of a resumed set, in order; none: unknown."""
    with open(os.path.join(work, "elapsed.txt"), "w") as f:
        f.write("21.4 min for 480 runs, 2 at a time\n\n10.2 min for 200 runs, 2 at a time\n")
    got = reproduce.runs_note(work, "elapsed.txt")
    check(got == "21.4 min for 480 runs, 2 at a time; then 10.2 min for 200 runs, 2 at a time",
          f"runs_note: {got}")
    check(reproduce.runs_note(work, "absent.txt") == "unknown", "no note: unknown")
    reproduce.remove_quietly(os.path.join(work, "elapsed.txt"))
    reproduce.remove_quietly(os.path.join(work, "elapsed.txt"))  # gone already: no error
    check(not os.path.exists(os.path.join(work, "elapsed.txt")), "removed")


def mapped_run(path, policy, exits):
    """A run over tests/scripts/tiny.net.xml whose one vehicle departs at 0 and leaves E0 and E1
    at these times; no vehroutes.xml for exits None."""
    os.makedirs(path, exist_ok=True)
    net = os.path.join(os.path.dirname(os.path.abspath(__file__)), "tiny.net.xml")
    with open(os.path.join(path, "metrics.json"), "w") as f:
        json.dump({"policy": policy, "provenance": {"net": net}}, f)
    if exits:
        with open(os.path.join(path, "vehroutes.xml"), "w") as f:
            f.write(f'<routes><vehicle id="v" depart="0"><route edges="E0 E1" exitTimes="{exits}"/>'
                    "</vehicle></routes>\n")


def maps(reproduce, work):
    """Grid 4x4, seed 1: the device's vehicle leaves E0 at 10 and E1 at 30 (10 s, 20 s), bayes's
    at 10 and 25 (10 s, 15 s): E1 -5, E0 0. Cologne3's device run has no vehroutes.xml: said so.
    Without any mappable network the section goes."""
    runs = {("Grid 4x4", "sumo-rerouting"): "10 30", ("Grid 4x4", "bayes"): "10 25",
            ("Cologne3", "sumo-rerouting"): None, ("Cologne3", "bayes"): "5 9"}
    jobs = []
    for (net, mode), exits in runs.items():
        out = os.path.join(work, reproduce.slug(net), mode)
        mapped_run(out, mode, exits)
        jobs.append({"key": ("3", net, mode, 1, None), "out": out})
    page = os.path.join(work, "page.md")
    lines = reproduce.maps_section(jobs, 1, page)
    check(lines[0] == "## Where time is won and lost (seed 1, bayes against the device)",
          f"maps: {lines[:1]}")
    grid = lines.index("### Grid 4x4")
    want = ["### Grid 4x4", "", "![Grid 4x4](page-maps/grid4x4.png)", "",
            "vehicle-seconds on the net's edges: sumo-rerouting 30, bayes 25, "
            "bayes - sumo-rerouting -5", "| edge | sumo-rerouting s | bayes s | difference s |",
            "|---|---|---|---|", "| E1 | 20 | 15 | -5 |", "| E0 | 10 | 10 | +0 |", ""]
    check(lines[grid:grid + len(want)] == want, "maps, Grid 4x4:\n" + "\n".join(lines))
    check(os.path.getsize(os.path.join(work, "page-maps", "grid4x4.png")) > 0, "no Grid 4x4 map")
    cologne = lines.index("### Cologne3")
    missing = os.path.join(work, "cologne3", "sumo-rerouting", "vehroutes.xml")
    check(lines[cologne + 2].startswith(f"No map: {missing} is missing"), f"maps: {lines}")
    check(reproduce.maps_section([j for j in jobs if "Cologne3" in j["key"]], 1, page) == [],
          "no network mapped: no section")


def table3_run(loss, arrived, count=10, uncontrolled_arrived=20):
    group = lambda a, n, t: {"count": n, "arrived": a, "time_loss": t, "travel_time": 100,
                             "waiting_time": 10}
    return {"groups": {"controlled": group(arrived, count, loss),
                       "uncontrolled": group(uncontrolled_arrived, 20, 50),
                       "all": group(arrived + uncontrolled_arrived, count + 20, 50)},
            "decisions": {"count": 7}, "timing": {"wall_s": 1.0},
            "released": {"by_cause": {"inconsistent": 1, "simulator": 0, "unroutable": 0}}}


def overhead(reproduce):
    """Ratios paired by round, worked out by hand. At 0.3, static 10, 20, 10, 10, 10 s (round 2
    drifted slow) and bayes 11, 22, 12, 11.5, 13 s: ratios 1.1, 1.1, 1.2, 1.15, 1.3, median 1.15
    (met, at the target), where min(bayes) / min(static) would say 1.1. bayes+coord lacks round 5:
    ratios 1.0, 1.0, 1.3, 1.3, median 1.15 of 4 rounds. At 1.0 only rounds 1-2 ran: static 10, 10,
    bayes 16, 14: median 1.5 (met); bayes+coord 20 in round 1 only: 2.0, missed."""
    net, seed = reproduce.OVERHEAD_NET, 1
    walls = {0.3: {"static": [10, 20, 10, 10, 10], "bayes": [11, 22, 12, 11.5, 13],
                   "bayes+coord": [10, 20, 13, 13]},
             1.0: {"static": [10, 10], "bayes": [16, 14], "bayes+coord": [20]}}
    metrics = {("overhead", net, mode, seed, r + 1, p): {"timing": {"wall_s": w}}
               for p, modes in walls.items() for mode, ws in modes.items()
               for r, w in enumerate(ws)}
    got = reproduce.overhead_lines(metrics, seed)[2:]
    want = ["| 0.3 | static | 10.0, 20.0, 10.0, 10.0, 10.0 | 10.0 | 1 x |  |",
            "| 0.3 | bayes | 11.0, 22.0, 12.0, 11.5, 13.0 | 12.0 | 1.15 x (1.10-1.30, 5 rounds) | "
            "<= 1.15 x: met |",
            "| 0.3 | bayes+coord | 10.0, 20.0, 13.0, 13.0 | 13.0 | 1.15 x (1.00-1.30, 4 rounds) | "
            "<= 1.15 x: met |",
            "| 1 | static | 10.0, 10.0 | 10.0 | 1 x |  |",
            "| 1 | bayes | 16.0, 14.0 | 15.0 | 1.50 x (1.40-1.60, 2 rounds) | <= 1.5 x: met |",
            "| 1 | bayes+coord | 20.0 | 20.0 | 2.00 x (2.00-2.00, 1 round) | <= 1.5 x: missed |"]
    check(got == want, "overhead rows:\n" + "\n".join(got) + "\nwant\n" + "\n".join(want))
    del walls[1.0]
    metrics = {k: v for k, v in metrics.items() if k[5] == 0.3}
    check(len(reproduce.overhead_lines(metrics, seed)) == 2 + 3, "one penetration: its rows only")
    check(reproduce.overhead_lines({}, seed) == [], "no overhead runs: no table")
    # bayes only in a round static lacks: nothing to pair it with, said so; the header has the
    # rows' six columns.
    lonely = {("overhead", net, "static", seed, 1, 0.3): {"timing": {"wall_s": 10.0}},
              ("overhead", net, "bayes", seed, 2, 0.3): {"timing": {"wall_s": 12.0}}}
    lines = reproduce.overhead_lines(lonely, seed)
    check(lines[3] == "| 0.3 | bayes | 12.0 | 12.0 | no paired round |  |", f"unpaired: {lines}")
    check(all(line.count("|") == 7 for line in lines), f"columns: {lines}")
    # The planned runs carry the keys the report reads: every mode of every round at each
    # penetration, in turn, each in its own directory, the penetration in the key and the argv.
    jobs = reproduce.plan_overhead("DATA", "RUNS", "sim", seed)
    modes = [m for m, _ in reproduce.OVERHEAD_MODES]
    check(len(jobs) == len(reproduce.OVERHEAD_PENETRATIONS) * reproduce.OVERHEAD_ROUNDS * len(modes),
          f"{len(jobs)} overhead jobs")
    check(len({j["key"] for j in jobs}) == len(jobs) and len({j["out"] for j in jobs}) == len(jobs),
          "overhead keys and directories are unique")
    for i, job in enumerate(jobs):
        argv = job["argv"]
        check(job["key"][2] == modes[i % len(modes)], f"job {i} is out of turn: {job['key']}")
        check(float(argv[argv.index("--penetration") + 1]) == job["key"][5],
              f"job {i}'s penetration: {argv}")
    planned = {j["key"]: {"timing": {"wall_s": 10.0}} for j in jobs}
    rows = reproduce.overhead_lines(planned, seed)[2:]
    check(len(rows) == len(reproduce.OVERHEAD_PENETRATIONS) * len(modes) and
          all(" 1 x " in r or "1.00 x" in r for r in rows), "planned keys read back:\n" + "\n".join(rows))


def evaluation(reproduce):
    """The evaluation table, worked out by hand on three seeds. Grid 4x4: the device at 100 s,
    bayes at 80, 85, 90 s: -20, -15, -10 %, mean -15, sd 5, half-width 4.303 x 5 / sqrt(3) =
    12.42: [-27.4, -2.6], met at exactly -15 %; the stronger device at 95 s: bayes against it
    -15.79, -10.53, -5.26 % (mean -10.5, sd 5.26, half-width 13.07), it against the device -5 %.
    Cologne3: bayes at 95, 105, 100 s, mean 0, interval [-12.4, +12.4]: missed twice.
    Then Grid 4x4's seed 8 with one controlled vehicle short and the uncontrolled 15 % slower
    (+5 % over the seeds): missed for those two."""
    seeds = [7, 8, 9]
    key = lambda net, mode, seed: ("E", net, mode, seed, None)
    metrics = {}
    for i, s in enumerate(seeds):
        metrics[key("Grid 4x4", "sumo-rerouting", s)] = table3_run(100, 10)
        metrics[key("Grid 4x4", "stronger device", s)] = table3_run(95, 10)
        metrics[key("Grid 4x4", "bayes", s)] = table3_run(80 + 5 * i, 10)
        metrics[key("Cologne3", "sumo-rerouting", s)] = table3_run(100, 10)
        metrics[key("Cologne3", "bayes", s)] = table3_run((95, 105, 100)[i], 10)
    lines = reproduce.evaluation_lines(metrics, seeds)
    want = ["| Grid 4x4 | 30/30 (30/30) | -15.0 [-27.4, -2.6] | +0.0 [+0.0, +0.0] | met | "
            "-10.5 [-23.6, +2.5] | -5.0 [-5.0, -5.0] |",
            "| Cologne3 | 30/30 (30/30) | +0.0 [-12.4, +12.4] | +0.0 [+0.0, +0.0] | "
            "missed: above -15 %, interval not below 0 | no seed with both runs | "
            "no seed with both runs |"]
    check(lines[2:] == want, "evaluation rows:\n" + "\n".join(lines[2:]) + "\nwant\n" +
          "\n".join(want))
    check(all(line.count("|") == 8 for line in lines), f"evaluation columns: {lines}")
    short = table3_run(85, 9)
    short["groups"]["uncontrolled"]["time_loss"] = 57.5  # +15 %: +5 % over the seeds
    metrics[key("Grid 4x4", "bayes", 8)] = short
    row = reproduce.evaluation_lines(metrics, seeds)[2]
    check(row == "| Grid 4x4 | 29/30 (30/30) | -15.0 [-27.4, -2.6] | +5.0 [-16.5, +26.5] | "
          "missed: uncontrolled above +2 %, not all controlled arrived | -10.5 [-23.6, +2.5] | "
          "-5.0 [-5.0, -5.0] |", f"evaluation misses: {row}")
    # At exactly +2 % the uncontrolled pass; one seed has no interval, so it cannot be below 0.
    short["groups"]["uncontrolled"]["time_loss"] = 53
    short["groups"]["controlled"]["arrived"] = 10
    check(reproduce.evaluation_verdict(metrics, "Grid 4x4", seeds) == "met", "at +2 %: met")
    check(reproduce.evaluation_verdict(metrics, "Grid 4x4", [7]) ==
          "missed: interval not below 0", "one seed: no interval")
    evaluated = reproduce.targets_section(metrics, [1], seeds)
    check(evaluated[0] == "## Verdicts on the evaluation seeds (penetration 0.3)" and
          "Seeds 7-9 (3)," in evaluated[2] and evaluated[4:8] == lines[:2] + [
              reproduce.evaluation_lines(metrics, seeds)[2], want[1]] and
          evaluated[9].startswith("## Targets"), "targets_section with evaluation rows:\n" +
          "\n".join(evaluated[:10]))
    check(reproduce.evaluation_lines({k: v for k, v in metrics.items() if k[1] != "Grid 4x4"},
                                     seeds)[2:] == [want[1]], "a net without runs has no row")
    check(reproduce.evaluation_lines({}, seeds) == [], "no evaluation runs: no table")
    check([reproduce.seeds_text(x) for x in ([301, 302, 303], [7, 8, 9, 11], [1, 2], [])] ==
          ["301-303", "7, 8, 9, 11", "1, 2", "none"], "seeds_text")
    check(reproduce.targets_section({}, [1], seeds)[0].startswith("## Targets"),
          "without evaluation runs the targets section comes first")
    # The planned runs: every network, mode and seed, each in its own directory, the stronger
    # device's options on its runs alone, and the keys the report reads.
    jobs = reproduce.plan_evaluation("DATA", "RUNS", "sim", seeds)
    modes = reproduce.EVALUATION_MODES
    check(len(jobs) == len(reproduce.NETWORKS) * len(seeds) * len(modes) and
          len({j["out"] for j in jobs}) == len(jobs), f"{len(jobs)} evaluation jobs")
    for job in jobs:
        argv, mode = job["argv"], job["key"][2]
        stronger = " ".join(reproduce.STRONGER_DEVICE) in " ".join(argv)
        check(stronger == (mode == "stronger device"), f"{mode}: {argv}")
        check(argv[argv.index("--seed") + 1] == str(job["key"][3]), f"seed of {argv}")
        check(argv[argv.index("--policy") + 1] == ("bayes" if mode == "bayes" else
                                                   "sumo-rerouting"), f"policy of {argv}")
        net = next(n for n in reproduce.NETWORKS if n["name"] == job["key"][1])
        check(argv[argv.index("--sumocfg") + 1] == os.path.join("DATA", net["cfg"]) and
              all(x in argv for x in net["extra"]), f"net of {argv}")
        check(argv[argv.index("--penetration") + 1] == "0.3", f"penetration of {argv}")
    tables = reproduce.plan("DATA", "RUNS", "sim", seeds)
    check(not {j["out"] for j in jobs} & {j["out"] for j in tables},
          "evaluation and table directories are apart")
    planned = {j["key"]: table3_run(100, 10) for j in jobs}
    rows = reproduce.evaluation_lines(planned, seeds)[2:]
    check(len(rows) == len(reproduce.NETWORKS) and all("| +0.0 [+0.0, +0.0] |" in r for r in rows),
          "planned keys read back:\n" + "\n".join(rows))


def coordination(reproduce):
    """Coordination on against off, worked out by hand on three seeds, off at 100 s each. At 1.0
    Grid 4x4, Hangzhou 4x4 and Ingolstadt21 on at 90, 95, 94 s: -10, -5, -6 %, mean -7, sd 2.646,
    half-width 4.303 x 2.646 / sqrt(3) = 6.57: [-13.6, -0.4]; Cologne3 +1 % exactly (not raised);
    Grid 4x4 at 0.6 too (a row, not in the verdict): met. Then Cologne3 at +2 %: missed."""
    seeds = [7, 8, 9]
    run = lambda loss: {"groups": {"all": {"count": 30, "arrived": 30, "time_loss": loss}}}
    metrics = {}
    for i, s in enumerate(seeds):
        for net in ("Grid 4x4", "Hangzhou 4x4", "Ingolstadt21"):
            metrics[("C", net, "bayes", s, 1.0)] = run(100)
            metrics[("C", net, "bayes+coord", s, 1.0)] = run((90, 95, 94)[i])
        metrics[("C", "Cologne3", "bayes", s, 1.0)] = run(100)
        metrics[("C", "Cologne3", "bayes+coord", s, 1.0)] = run(101)
        metrics[("C", "Grid 4x4", "bayes", s, 0.6)] = run(100)
        metrics[("C", "Grid 4x4", "bayes+coord", s, 0.6)] = run(100)
    lines = reproduce.coordination_lines(metrics, seeds)
    lowered = "| -7.0 [-13.6, -0.4] (-10, -5, -6) | 90/90 (90/90) |"
    want = ["| Grid 4x4 | 0.6 | +0.0 [+0.0, +0.0] (+0, +0, +0) | 90/90 (90/90) |",
            "| Grid 4x4 | 1 " + lowered, "| Hangzhou 4x4 | 1 " + lowered,
            "| Cologne3 | 1 | +1.0 [+1.0, +1.0] (+1, +1, +1) | 90/90 (90/90) |",
            "| Ingolstadt21 | 1 " + lowered, "",
            "Verdict at penetration 1: met: 3 networks at -5 % or lower (3 needed), none raised "
            "above +1 %."]
    check(lines[2:] == want, "coordination rows:\n" + "\n".join(lines[2:]) + "\nwant\n" +
          "\n".join(want))
    check(all(line.count("|") == 5 for line in lines[:-2]), f"coordination columns: {lines}")
    for s in seeds:
        metrics[("C", "Cologne3", "bayes+coord", s, 1.0)] = run(102)
    check(reproduce.coordination_lines(metrics, seeds)[-1] ==
          "Verdict at penetration 1: missed: 3 networks at -5 % or lower (3 needed), raised above "
          "+1 % on Cologne3.", "raised on one network")
    del metrics[("C", "Ingolstadt21", "bayes", 7, 1.0)]
    rows = [r for r in reproduce.coordination_lines(metrics, seeds) if "Ingolstadt21" in r]
    check(rows == ["| Ingolstadt21 | 1 | -5.5 [-11.9, +0.9] (-5, -6) | 90/90 (60/60) |"],
          f"a seed without its off run is left out of the pairs: {rows}")
    check(reproduce.coordination_lines({}, seeds) == [], "no coordination runs: no table")
    check(reproduce.coordination_section({}, seeds) == [], "no coordination runs: no section")
    jobs = reproduce.plan_coordination("DATA", "RUNS", "sim", seeds)
    check(len(jobs) == len(reproduce.NETWORKS) * len(reproduce.COORDINATION_PENETRATIONS) *
          len(seeds) * 2 and len({j["out"] for j in jobs}) == len(jobs), f"{len(jobs)} jobs")
    for job in jobs:
        argv, mode = job["argv"], job["key"][2]
        check(argv[argv.index("--coordination") + 1] == ("on" if mode == "bayes+coord" else "off")
              and float(argv[argv.index("--penetration") + 1]) == job["key"][4] and
              argv[argv.index("--policy") + 1] == "bayes", f"{job['key']}: {argv}")
    planned = {j["key"]: run(100) for j in jobs}
    check(len(reproduce.coordination_lines(planned, seeds)) == 2 + 10 + 2,
          "planned keys read back: a row per network and penetration")


def paired(reproduce, key):
    """Three seeds, the device at 100 s each, bayes at 90, 80, 70 s: changes -10, -20, -30 %, their
    mean -20, standard deviation 10, so the 95 % interval is -20 +- 4.303 x 10 / sqrt(3) = +- 24.8:
    [-44.8, +4.8]. One seed: its change, no interval. Beyond 30 degrees of freedom the quantile
    of the table's row at or below them."""
    seeds = [1, 2, 3]
    metrics = {key("sumo-rerouting", s): table3_run(100, 10) for s in seeds}
    metrics.update({key("bayes", s): table3_run(100 - 10 * s, 10) for s in seeds})
    row = reproduce.summary3(metrics, seeds)[2]
    check("| -20.0 % (-10, -20, -30) | -20.0 [-44.8, +4.8] |" in row, f"paired interval: {row}")
    row = reproduce.summary3(metrics, [2])[2]
    check("| -20.0 % (-20) | -20.0 (one seed) |" in row, f"one seed: {row}")
    centre, low, high = reproduce.paired_interval([1.0] * 40)
    check((centre, low, high) == (1.0, 1.0, 1.0), f"40 equal seeds: {centre} [{low}, {high}]")
    for n, t in ((40, 2.042), (41, 2.021), (61, 2.000), (200, 1.980)):  # df 39, 40, 60, 199
        values = [0.0, 2.0] * (n // 2) + [1.0] * (n % 2)
        sd = (sum((v - 1) ** 2 for v in values) / (n - 1)) ** 0.5
        centre, low, high = reproduce.paired_interval(values)
        check(abs(high - 1 - t * sd / n ** 0.5) < 1e-9, f"{n} seeds: [{low}, {high}], t {t}")
    check(reproduce.paired_text([]) == "no seed with both runs", "no paired seed")


def verdicts(reproduce):
    """Grid 4x4: bayes loses 20 % less time than the device (80 against 100 s) and arrives as
    many: met. Then one controlled vehicle fewer arrives on seed 2: missed, saying why."""
    key = lambda mode, seed: ("3", "Grid 4x4", mode, seed, None)
    metrics = {key("sumo-rerouting", s): table3_run(100, 10) for s in SEEDS}
    metrics.update({key("bayes", s): table3_run(80, 10) for s in SEEDS})
    rows = reproduce.summary3(metrics, SEEDS)[2:]
    want = ("| Grid 4x4 | bayes | 20/20 (20/20) | 40/40 (40/40) | -20.0 % (-20, -20) | "
            "-20.0 [-20.0, -20.0] | +0.0 % | met | 28.0 -> 7.4 (-74 %) |")
    check(rows == [want], "summary3:\n" + "\n".join(rows) + "\nwant\n" + want)
    check(all(line.count("|") == 10 for line in reproduce.summary3(metrics, SEEDS)),
          "summary3: nine columns in every line")
    paired(reproduce, key)
    metrics[key("bayes", 2)] = table3_run(80, 9)
    rows = reproduce.summary3(metrics, SEEDS)[2:]
    check(len(rows) == 1 and "| 19/20 (20/20) |" in rows[0] and "missed (fewer arrived)" in rows[0],
          "summary3 with fewer arrivals: " + "\n".join(rows))
    table = reproduce.table3_rows(metrics, "Grid 4x4", SEEDS)
    check(any(line.startswith("| bayes | 19/20 | 40/40 |") and "| 2 |" in line for line in table),
          "table3_rows: arrivals of both groups and the released count:\n" + "\n".join(table))


if __name__ == "__main__":
    main()
