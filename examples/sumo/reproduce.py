#!/usr/bin/env python3
"""The paper's SUMO experiments with dynroute-sumo, written up as docs/results.md.

Table 3: on each of the five networks, 30 % of the vehicles controlled, every mode (SUMO's static
routes, SUMO's rerouting device every 60 s, dynroute's argmin, rules and bayes policies, bayes with
coordination), three seeds. Table 5: the request experiment, 1 / 5 / 10 / 15 % of the vehicles
travelling the paper's origin-destination pair (SUMO.md), those vehicles alone controlled, with
static, sumo-rerouting and bayes with coordination off and on. The verdicts: on ten evaluation
seeds (301-310, --evaluation-seeds) that no default was chosen on, bayes against the device and a
stronger device at 30 %, and bayes with coordination on against off at 60 % and 100 %.

Every run is one independent command line:

    reproduce.py DATA_DIR [--jobs N]           run them here, N at a time, then write the doc
    reproduce.py DATA_DIR --emit-jobs FILE     only write the command lines, one per line
                                               (GNU parallel, a Slurm job array), then run
    reproduce.py DATA_DIR --report-only        to write the doc from the runs' metrics.json

The controller overhead is timed apart, after the tables' runs: on Ingolstadt21 (seed 1), at
penetration 0.3 and 1.0, static, bayes and bayes with coordination one run at a time, five rounds
in turn (static, bayes, bayes+coord, static, ...). Each round's run of a mode is divided by the
same round's static run, and the median of those ratios is reported with their range: on this VM
the same run took 8 to 24 s within an hour, and runs next to each other in time drift least.
With --emit-jobs these runs go to FILE.serial, in order, to be run one at a time on an otherwise
idle machine.

A run whose DIR/metrics.json exists (complete) is not run again unless --force.
DATA_DIR is ../shared/data (the nets' folders as its README lists them).
"""
import argparse
import concurrent.futures
import importlib.util
import json
import os
import platform
import shlex
import subprocess
import sys
import time
import xml.etree.ElementTree as ET

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

# The paper's networks: configuration under DATA_DIR, extra options, the request experiment's
# origin and destination, and the paper's own figures (Table 3: dynamic Dijkstra / DynamicRouteGPT
# time loss at 30 %; Table 5: travel time of the requested vehicles at 1 / 5 / 10 / 15 %).
NETWORKS = [
    {"name": "Manhattan", "cfg": "xrouting_manhattan/scenario.portable.sumocfg.xml", "extra": [],
     "od": ("right0D0", "A2left2"), "paper3": (126.62, 55.36),
     "paper5": (236, 119.22, 293.27, 301.43)},
    {"name": "Grid 4x4", "cfg": "resco/grid4x4/grid4x4.sumocfg", "extra": [],
     "od": ("top2C3", "D3top3"), "paper3": (28.01, 7.36),
     "paper5": (95, 546.41, 916.53, 1313.79)},
    # The paper uses Hangzhou's first 30 minutes (1661 vehicles).
    {"name": "Hangzhou 4x4", "cfg": "hangzhou4x4/hangzhou_4x4_gudang_18041610_1h.sumocfg",
     "extra": ["--demand-until", "1800"], "od": ("road_0_4_0", "road_1_2_2"),
     "paper3": (79.70, 78.82), "paper5": (398, 834.51, 492.16, 455.67)},
    {"name": "Cologne3", "cfg": "resco/cologne3/cologne3.sumocfg", "extra": [],
     "od": ("31864804", "-4999334"), "paper3": None, "paper5": (48, 708.36, 1328, 1935)},
    {"name": "Ingolstadt21", "cfg": "resco/ingolstadt21/ingolstadt21.sumocfg", "extra": [],
     "od": ("-30482615#4", "-315358244"), "paper3": None,
     "paper5": (444, 1661, 1908.33, 3849.70)},
]
TABLE3_MODES = [("static", []), ("sumo-rerouting", []), ("argmin", []), ("rules", []),
                ("bayes", []), ("bayes+coord", ["--coordination", "on"])]
OVERHEAD_NET = "Ingolstadt21"
OVERHEAD_MODES = [("static", []), ("bayes", []), ("bayes+coord", ["--coordination", "on"])]
OVERHEAD_ROUNDS = 5
OVERHEAD_PENETRATIONS = [0.3, 1.0]
# The speed issue's targets: a mode's median ratio to static, by penetration.
OVERHEAD_TARGETS = {0.3: 1.15, 1.0: 1.5}
TABLE5_MODES = [("static", []), ("sumo-rerouting", []), ("bayes", ["--coordination", "off"]),
                ("bayes+coord", ["--coordination", "on"])]
SHARES = [0.01, 0.05, 0.10, 0.15]
PENETRATION = 0.3
# The evaluation protocol (the traffic issue): the defaults are tuned on --seeds (1-3); every
# verdict against the device comes from these seeds, which no choice was made on. The stronger
# device is a sensitivity row only: rerouting every 10 s on times split by turn, with SUMO's
# penalty for the signals' red time.
EVALUATION_SEEDS = list(range(301, 311))
STRONGER_DEVICE = ["--rerouting-period", "10", "--sumo-arg=--weights.separate-turns",
                   "--sumo-arg=1", "--sumo-arg=--weights.tls-penalty", "--sumo-arg=1"]
EVALUATION_MODES = [("sumo-rerouting", "sumo-rerouting", []),
                    ("stronger device", "sumo-rerouting", STRONGER_DEVICE),
                    ("bayes", "bayes", [])]
# Coordination where it must matter (the traffic issue): bayes with coordination on and off at
# these penetrations, on the evaluation seeds; the verdict wants -5 % on three networks at 1.0 and
# never more than +1 %.
COORDINATION_PENETRATIONS = [0.6, 1.0]
COORDINATION_MODES = [("bayes", "bayes", ["--coordination", "off"]),
                      ("bayes+coord", "bayes", ["--coordination", "on"])]
# A decision offers a close alternative when its second-best candidate's expected time is at most
# this many times the best's (the room-for-routing table).
CLOSE_ALTERNATIVE = 1.25


def slug(text):
    return text.lower().replace(" ", "").replace("+", "-")


def job(key, out, base, policy, options, penetration):
    """One run: base (the binary and the net's options), the policy and its options, the
    penetration and the seed (key[3]), written to out."""
    argv = [*base, "--policy", policy, *options, "--penetration", str(penetration), "--seed",
            str(key[3]), "--out", out]
    return {"key": key, "out": out, "argv": argv}


def plan(data_dir, runs_dir, sim, seeds):
    """Every run as {"key", "out", "argv"}: Table 3 first, then Table 5."""
    jobs = []
    for net in NETWORKS:
        cfg = os.path.join(data_dir, net["cfg"])
        base = [sim, "--sumocfg", cfg, *net["extra"]]
        for seed in seeds:
            for mode, options in TABLE3_MODES:
                out = os.path.join(runs_dir, "table3", slug(net["name"]), f"{slug(mode)}-s{seed}")
                jobs.append(job(("3", net["name"], mode, seed, None), out, base,
                                mode.split("+")[0], options, PENETRATION))
            for share in SHARES:
                request = f"{net['od'][0]}:{net['od'][1]}:{share}"
                for mode, options in TABLE5_MODES:
                    out = os.path.join(runs_dir, "table5", slug(net["name"]),
                                       f"{slug(mode)}-rp{round(share * 100)}-s{seed}")
                    argv = [*base, "--policy", mode.split("+")[0], *options, "--penetration", "0",
                            "--request", request, "--seed", str(seed), "--out", out]
                    jobs.append({"key": ("5", net["name"], mode, seed, share), "out": out,
                                 "argv": argv})
    jobs.sort(key=lambda j: j["key"][0])
    return jobs


def plan_matrix(data_dir, runs_dir, sim, seeds, table, modes, penetrations, by_penetration):
    """Every network x penetration x seed x (mode, policy, options) under runs_dir/table[1],
    keyed (table[0], network, mode, seed, penetration if by_penetration else None); with
    by_penetration the directory's name says the penetration too."""
    jobs = []
    for net in NETWORKS:
        base = [sim, "--sumocfg", os.path.join(data_dir, net["cfg"]), *net["extra"]]
        for penetration in penetrations:
            tag = f"-p{penetration:g}" if by_penetration else ""
            for seed in seeds:
                for mode, policy, options in modes:
                    out = os.path.join(runs_dir, table[1], slug(net["name"]),
                                       f"{slug(mode)}{tag}-s{seed}")
                    key = (table[0], net["name"], mode, seed,
                           penetration if by_penetration else None)
                    jobs.append(job(key, out, base, policy, options, penetration))
    return jobs


def plan_evaluation(data_dir, runs_dir, sim, seeds):
    """The evaluation runs: every network, EVALUATION_MODES at PENETRATION, each seed."""
    return plan_matrix(data_dir, runs_dir, sim, seeds, ("E", "evaluation"), EVALUATION_MODES,
                       [PENETRATION], by_penetration=False)


def plan_coordination(data_dir, runs_dir, sim, seeds):
    """Coordination on and off at COORDINATION_PENETRATIONS: every network, each seed."""
    return plan_matrix(data_dir, runs_dir, sim, seeds, ("C", "coordination"),
                       COORDINATION_MODES, COORDINATION_PENETRATIONS, by_penetration=True)


def plan_overhead(data_dir, runs_dir, sim, seed):
    """The overhead runs in the order they must run, one at a time: rounds of every mode."""
    net = next(n for n in NETWORKS if n["name"] == OVERHEAD_NET)
    base = [sim, "--sumocfg", os.path.join(data_dir, net["cfg"]), *net["extra"]]
    jobs = []
    for penetration in OVERHEAD_PENETRATIONS:
        for round_ in range(1, OVERHEAD_ROUNDS + 1):
            for mode, options in OVERHEAD_MODES:
                out = os.path.join(runs_dir, "overhead", slug(net["name"]),
                                   f"{slug(mode)}-p{penetration:g}-s{seed}-r{round_}")
                jobs.append({"key": ("overhead", net["name"], mode, seed, round_, penetration),
                             "out": out,
                             "argv": [*base, "--policy", mode.split("+")[0], *options,
                                      "--penetration", str(penetration), "--seed", str(seed),
                                      "--out", out]})
    return jobs


def finished(job):
    try:
        with open(os.path.join(job["out"], "metrics.json")) as f:
            return json.load(f).get("complete", False)
    except (OSError, ValueError):
        return False


def run_one(job):
    os.makedirs(job["out"], exist_ok=True)
    started = time.monotonic()
    with open(os.path.join(job["out"], "log.txt"), "w") as log:
        log.write(shlex.join(job["argv"]) + "\n")
        log.flush()
        code = subprocess.run(job["argv"], stdout=log, stderr=subprocess.STDOUT,
                              env={**os.environ, "SUMO_HOME": os.environ.get(
                                  "SUMO_HOME", "/usr/share/sumo")}).returncode
    return code, time.monotonic() - started


def run_all(jobs, workers, note):
    """Runs the jobs, `workers` at a time, with one progress line per finished run; writes the
    wall time to the file `note`."""
    todo = [j for j in jobs if not finished(j)]
    print(f"reproduce: {len(jobs) - len(todo)} of {len(jobs)} runs already done, "
          f"{len(todo)} to run with {workers} at a time", file=sys.stderr)
    failed = []
    started = time.monotonic()
    with concurrent.futures.ThreadPoolExecutor(max_workers=workers) as pool:
        futures = {pool.submit(run_one, j): j for j in todo}
        for done, future in enumerate(concurrent.futures.as_completed(futures), 1):
            job = futures[future]
            code, seconds = future.result()
            if code != 0:
                failed.append(job)
            elapsed = time.monotonic() - started
            eta = elapsed * (len(todo) - done) / done
            print(f"reproduce: [{done}/{len(todo)}] {os.path.relpath(job['out'])} "
                  f"{'ok' if code == 0 else f'FAILED (exit {code})'} in {seconds:.0f} s, "
                  f"ETA {eta / 60:.0f} min", file=sys.stderr)
    if not todo:
        return failed
    with open(note, "a") as f:  # one line per invocation: a resumed set keeps its earlier parts
        f.write(f"{(time.monotonic() - started) / 60:.1f} min for {len(todo)} runs, "
                f"{workers} at a time\n")
    for job in failed:
        print(f"reproduce: failed: {shlex.join(job['argv'])} (see {job['out']}/log.txt)",
              file=sys.stderr)
    return failed


def load_metrics(jobs):
    metrics = {}
    for job in jobs:
        try:
            with open(os.path.join(job["out"], "metrics.json")) as f:
                metrics[job["key"]] = json.load(f)
        except (OSError, ValueError):
            pass
    return metrics


def mean(values):
    values = list(values)
    return sum(values) / len(values) if values else float("nan")


def group_mean(metrics, table, net, mode, seeds, group, field, share=None):
    return mean(metrics[(table, net, mode, s, share)]["groups"][group][field] for s in seeds
                if (table, net, mode, s, share) in metrics)


def arrived_text(metrics, table, net, mode, seeds, group, share=None):
    runs = [metrics[(table, net, mode, s, share)]["groups"][group] for s in seeds
            if (table, net, mode, s, share) in metrics]
    return f"{sum(g['arrived'] for g in runs)}/{sum(g['count'] for g in runs)}"


def change(ours, theirs):
    return 100 * (ours - theirs) / theirs if theirs else float("nan")


# Student's t, 97.5 % quantile, by degrees of freedom (1-30, then 40, 60, 120); between two rows
# the lower one's (the wider interval).
T975 = [12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179,
        2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060,
        2.056, 2.052, 2.048, 2.045, 2.042]
T975_BEYOND = [(120, 1.980), (60, 2.000), (40, 2.021), (30, 2.042)]


def t975(df):
    if df <= len(T975):
        return T975[df - 1]
    return next(t for low, t in T975_BEYOND if df >= low)


def paired_interval(differences):
    """The mean of paired differences (one per seed) and its 95 % t interval: (mean, low, high);
    low and high are None for fewer than two seeds."""
    n = len(differences)
    centre = mean(differences)
    if n < 2:
        return centre, None, None
    sd = (sum((d - centre) ** 2 for d in differences) / (n - 1)) ** 0.5
    half = t975(n - 1) * sd / n ** 0.5
    return centre, centre - half, centre + half


def paired_text(differences):
    if not differences:
        return "no seed with both runs"
    centre, low, high = paired_interval(differences)
    if low is None:
        return f"{centre:+.1f} (one seed)"
    return f"{centre:+.1f} [{low:+.1f}, {high:+.1f}]"


def evaluation_verdict(metrics, net, seeds):
    """Whether bayes meets the traffic issue's evaluation targets on the net, and if not why."""
    centre, _, high = paired_interval(seed_changes(metrics, "E", net, "bayes", "sumo-rerouting",
                                                   seeds))
    others = mean(seed_changes(metrics, "E", net, "bayes", "sumo-rerouting", seeds,
                               "uncontrolled"))
    runs = [metrics[("E", net, "bayes", s, None)] for s in seeds if ("E", net, "bayes", s, None)
            in metrics]
    misses = [why for why, ok in (
        ("above -15 %", centre <= -15), ("interval not below 0", high is not None and high < 0),
        ("uncontrolled above +2 %", others <= 2),
        ("not all controlled arrived", all(r["groups"]["controlled"]["arrived"] ==
                                           r["groups"]["controlled"]["count"] for r in runs)))
        if not ok]
    return "met" if not misses else "missed: " + ", ".join(misses)


def evaluation_lines(metrics, seeds):
    """The evaluation table: per network, bayes against the device as paired differences."""
    if not any(k[0] == "E" for k in metrics):
        return []
    lines = ["| network | controlled arrived: bayes (device) | bayes vs device, paired "
             "[95 % interval] | uncontrolled vs device, paired | verdict (-15 %, interval < 0, "
             "+2 %, all arrive) | bayes vs the stronger device | the stronger device vs the "
             "device |", "|---" * 7 + "|"]
    for net in (n["name"] for n in NETWORKS):
        if not seed_changes(metrics, "E", net, "bayes", "sumo-rerouting", seeds):
            continue
        pairs = lambda mode, base, group="controlled": paired_text(
            seed_changes(metrics, "E", net, mode, base, seeds, group))
        counts = lambda mode: arrived_text(metrics, "E", net, mode, seeds, "controlled")
        lines.append(f"| {net} | {counts('bayes')} ({counts('sumo-rerouting')}) | "
                     f"{pairs('bayes', 'sumo-rerouting')} | "
                     f"{pairs('bayes', 'sumo-rerouting', 'uncontrolled')} | "
                     f"{evaluation_verdict(metrics, net, seeds)} | "
                     f"{pairs('bayes', 'stronger device')} | "
                     f"{pairs('stronger device', 'sumo-rerouting')} |")
    return lines


def coordination_changes(metrics, net, penetration, seeds):
    """Per seed with both runs: the % change of all vehicles' mean time loss, on against off."""
    out = []
    for s in seeds:
        on = metrics.get(("C", net, "bayes+coord", s, penetration))
        off = metrics.get(("C", net, "bayes", s, penetration))
        if on and off:
            out.append(change(on["groups"]["all"]["time_loss"], off["groups"]["all"]["time_loss"]))
    return out


def coordination_lines(metrics, seeds):
    """Per network and penetration: coordination on against off, paired, and the verdict."""
    if not any(k[0] == "C" for k in metrics):
        return []
    lines = ["| network | penetration | all vehicles' time loss, on vs off: paired [95 % interval] "
             "(per seed) | arrived: on (off) |", "|---" * 4 + "|"]
    lowered = 0
    raised = []
    for net in (n["name"] for n in NETWORKS):
        for penetration in COORDINATION_PENETRATIONS:
            changes = coordination_changes(metrics, net, penetration, seeds)
            if not changes:
                continue
            counts = lambda mode: arrived_text(metrics, "C", net, mode, seeds, "all", penetration)
            per_seed = ", ".join(f"{x:+.0f}" for x in changes)
            lines.append(f"| {net} | {penetration:g} | {paired_text(changes)} ({per_seed}) | "
                         f"{counts('bayes+coord')} ({counts('bayes')}) |")
            if penetration == 1.0:
                lowered += mean(changes) <= -5
                raised += [net] if mean(changes) > 1 else []
    met = lowered >= 3 and not raised
    lines += ["", f"Verdict at penetration 1: {'met' if met else 'missed'}: {lowered} network"
              f"{'' if lowered == 1 else 's'} at -5 % or lower (3 needed), "
              f"{'raised above +1 % on ' + ', '.join(raised) if raised else 'none raised above +1 %'}."]
    return lines


def released_total(run):
    """Vehicles the navigator released from control in one run (0 for runs before the count)."""
    return sum(run.get("released", {}).get("by_cause", {}).values())


def table3_rows(metrics, net, seeds):
    lines = ["| mode | controlled arrived | uncontrolled arrived | travel s | waiting s | time loss s "
             "| uncontrolled time loss s | all time loss s | decisions | released | wall s |",
             "|---" * 11 + "|"]
    for mode, _ in TABLE3_MODES:
        if ("3", net, mode, seeds[0], None) not in metrics:
            continue
        g = lambda group, field: group_mean(metrics, "3", net, mode, seeds, group, field)
        runs = [metrics[("3", net, mode, s, None)] for s in seeds if ("3", net, mode, s, None) in metrics]
        decisions = mean(run["decisions"]["count"] for run in runs)
        wall = mean(run["timing"]["wall_s"] for run in runs)
        released = sum(released_total(run) for run in runs)
        arrived = lambda group: arrived_text(metrics, "3", net, mode, seeds, group)
        lines.append(f"| {mode} | {arrived('controlled')} | {arrived('uncontrolled')} | "
                     f"{g('controlled', 'travel_time'):.1f} | {g('controlled', 'waiting_time'):.1f} "
                     f"| {g('controlled', 'time_loss'):.1f} | {g('uncontrolled', 'time_loss'):.1f} "
                     f"| {g('all', 'time_loss'):.1f} | {decisions:.0f} | {released} | {wall:.1f} |")
    return lines


def seed_changes(metrics, table, net, mode, base, seeds, group="controlled"):
    """Per seed with both runs: the % change of the group's mean time loss, mode against base."""
    out = []
    for s in seeds:
        a, b = metrics.get((table, net, mode, s, None)), metrics.get((table, net, base, s, None))
        if a and b:
            out.append(change(a["groups"][group]["time_loss"], b["groups"][group]["time_loss"]))
    return out


def verdict3(metrics, net, seeds, mode):
    """(controlled change %, uncontrolled change %, whether every seed's run arrived at least as
    many controlled and uncontrolled vehicles as the device's, per-seed controlled changes)."""
    ours = group_mean(metrics, "3", net, mode, seeds, "controlled", "time_loss")
    device = group_mean(metrics, "3", net, "sumo-rerouting", seeds, "controlled", "time_loss")
    ours_u = group_mean(metrics, "3", net, mode, seeds, "uncontrolled", "time_loss")
    device_u = group_mean(metrics, "3", net, "sumo-rerouting", seeds, "uncontrolled", "time_loss")
    arrived = True
    for s in seeds:
        a, b = metrics.get(("3", net, mode, s, None)), metrics.get(("3", net, "sumo-rerouting", s, None))
        if a and b:
            arrived = arrived and all(a["groups"][g]["arrived"] >= b["groups"][g]["arrived"]
                                      for g in ("controlled", "uncontrolled"))
    per_seed = seed_changes(metrics, "3", net, mode, "sumo-rerouting", seeds)
    return change(ours, device), change(ours_u, device_u), arrived, per_seed


def summary3(metrics, seeds):
    lines = ["| network | mode | controlled arrived (device) | uncontrolled arrived (device) | "
             "controlled time loss vs sumo-rerouting (per seed) | "
             "paired mean of the seeds' changes [95 % interval] | uncontrolled vs sumo-rerouting | "
             "targets (-15 %, +2 %, arrivals) | paper: dynamic Dijkstra -> DynamicRouteGPT |",
             "|---" * 9 + "|"]
    for net in NETWORKS:
        for mode in ("bayes", "bayes+coord"):
            if ("3", net["name"], mode, seeds[0], None) not in metrics:
                continue
            c, u, arrived, per_seed = verdict3(metrics, net["name"], seeds, mode)
            met = c <= -15 and u <= 2 and arrived
            paper = net["paper3"]
            paper_text = (f"{paper[0]:.1f} -> {paper[1]:.1f} ({change(paper[1], paper[0]):+.0f} %)"
                          if paper else "not in the paper")
            seeds_text = ", ".join(f"{x:+.0f}" for x in per_seed)
            counts = lambda m, g: arrived_text(metrics, "3", net["name"], m, seeds, g)
            lines.append(f"| {net['name']} | {mode} | {counts(mode, 'controlled')} "
                         f"({counts('sumo-rerouting', 'controlled')}) | "
                         f"{counts(mode, 'uncontrolled')} ({counts('sumo-rerouting', 'uncontrolled')})"
                         f" | {c:+.1f} % ({seeds_text}) | {paired_text(per_seed)} | {u:+.1f} % | "
                         f"{'met' if met else 'missed'}{'' if arrived else ' (fewer arrived)'} | "
                         f"{paper_text} |")
    return lines


def time_losses(tripinfo_path):
    """SUMO's timeLoss by id of the vehicles that arrived, s (with --tripinfo-output.write-unfinished
    the others are listed too, with arrival -1, and metrics.json's means leave them out)."""
    return {trip.get("id"): float(trip.get("timeLoss"))
            for _, trip in ET.iterparse(tripinfo_path)
            if trip.tag == "tripinfo" and float(trip.get("arrival", "0")) >= 0}


def close_alternative_vehicles(decisions_path):
    """Vehicles with at least one decision offering a close alternative (CLOSE_ALTERNATIVE)."""
    vehicles = set()
    with open(decisions_path) as f:
        for line in f:
            decision = json.loads(line)
            times = sorted(c["expected_time"] for c in decision["candidates"])
            if len(times) >= 2 and times[1] <= CLOSE_ALTERNATIVE * times[0]:
                vehicles.add(decision["vehicle"])
    return vehicles


def headroom_row(net, seeds, out_dir):
    """Over the seeds' bayes runs: (controlled, with a close alternative, their share of the
    device's controlled time loss, the cut on them that -15 % of the total needs, ours on them
    against the device; the last two None if they lost nothing under it), or None where a run is
    missing."""
    controlled = close = 0
    device_total = device_close = ours_close = 0.0
    for seed in seeds:
        ours_dir, device_dir = out_dir(net, "bayes", seed), out_dir(net, "sumo-rerouting", seed)
        try:
            vehicles = close_alternative_vehicles(os.path.join(ours_dir, "decisions.jsonl"))
            device = time_losses(os.path.join(device_dir, "tripinfo.xml"))
            ours = time_losses(os.path.join(ours_dir, "tripinfo.xml"))
            with open(os.path.join(device_dir, "metrics.json")) as f:
                group = json.load(f)["groups"]["controlled"]
        except (OSError, ValueError, ET.ParseError):
            return None
        controlled += group["count"]
        close += len(vehicles)
        device_total += group["time_loss"] * group["arrived"]
        both = [v for v in vehicles if v in device and v in ours]
        device_close += sum(device[v] for v in both)
        ours_close += sum(ours[v] for v in both)
    if not device_close:  # those with a choice lost nothing under the device (or there are none)
        return (controlled, close, 0.0, None, None)
    return (controlled, close, 100 * device_close / device_total,
            100 * 0.15 * device_total / device_close, change(ours_close, device_close))


def headroom_lines(jobs, seeds):
    """The room-for-routing table: a row per network whose runs are all there; none: no table."""
    dirs = {job["key"]: job["out"] for job in jobs}
    out_dir = lambda net, mode, seed: dirs.get(("3", net, mode, seed, None), "")
    lines = ["| network | controlled | with a close alternative | their share of the device's "
             "time loss | cut on them that -15 % needs | bayes on them vs sumo-rerouting |",
             "|---" * 6 + "|"]
    for net in NETWORKS:
        row = headroom_row(net["name"], seeds, out_dir)
        if row:
            cut = "-" if row[3] is None else f"{row[3]:.0f} %"
            ours = "-" if row[4] is None else f"{row[4]:+.0f} %"
            share = 100 * row[1] / max(1, row[0])
            lines.append(f"| {net['name']} | {row[0]} | {row[1]} ({share:.0f} %) | "
                         f"{row[2]:.0f} % | {cut} | {ours} |")
    return lines if len(lines) > 2 else []


def median(values):
    ordered = sorted(values)
    middle = len(ordered) // 2
    return ordered[middle] if len(ordered) % 2 else (ordered[middle - 1] + ordered[middle]) / 2


def overhead_walls(metrics, seed, penetration):
    """{mode: {round: wall s}} of the overhead runs that finished."""
    return {mode: {r: metrics[key]["timing"]["wall_s"] for r in range(1, OVERHEAD_ROUNDS + 1)
                   if (key := ("overhead", OVERHEAD_NET, mode, seed, r, penetration)) in metrics}
            for mode, _ in OVERHEAD_MODES}


def overhead_lines(metrics, seed):
    """Per penetration and mode: each round's wall time, the median, and the median and range of
    the rounds' ratios to the same round's static run, against the target."""
    lines = []
    for penetration in OVERHEAD_PENETRATIONS:
        walls = overhead_walls(metrics, seed, penetration)
        if not walls["static"]:
            continue
        target = OVERHEAD_TARGETS[penetration]
        if not lines:
            lines = ["| penetration | mode | wall s per round | median s | ratio to static, "
                     "median (range) | target |", "|---" * 6 + "|"]
        for mode, _ in OVERHEAD_MODES:
            rounds = walls[mode]
            if not rounds:
                continue
            ratios = [rounds[r] / walls["static"][r] for r in rounds if r in walls["static"]]
            cells = [f"{penetration:g}", mode, ", ".join(f"{rounds[r]:.1f}" for r in sorted(rounds)),
                     f"{median(rounds.values()):.1f}"]
            if mode == "static" or not ratios:
                cells += ["1 x" if mode == "static" else "no paired round", ""]
            else:
                verdict = "met" if median(ratios) <= target else "missed"
                rounds_text = f"{len(ratios)} round" + ("s" if len(ratios) != 1 else "")
                cells += [f"{median(ratios):.2f} x ({min(ratios):.2f}-{max(ratios):.2f}, "
                          f"{rounds_text})", f"<= {target:g} x: {verdict}"]
            lines.append("| " + " | ".join(cells) + " |")
    return lines


def table5_rows(metrics, net, seeds):
    header = "| share | requested | " + " | ".join(
        f"{mode} travel s" for mode, _ in TABLE5_MODES) + " | " + " | ".join(
        f"{mode} time loss s" for mode, _ in TABLE5_MODES) + " | paper travel s |"
    lines = [header, "|---" * (3 + 2 * len(TABLE5_MODES)) + "|"]
    for i, share in enumerate(SHARES):
        if ("5", net["name"], "static", seeds[0], share) not in metrics:
            continue
        g = lambda mode, field: group_mean(metrics, "5", net["name"], mode, seeds, "requested",
                                           field, share)
        travel = " | ".join(f"{g(mode, 'travel_time'):.1f}" for mode, _ in TABLE5_MODES)
        loss = " | ".join(f"{g(mode, 'time_loss'):.1f}" for mode, _ in TABLE5_MODES)
        arrived = arrived_text(metrics, "5", net["name"], "bayes+coord", seeds, "requested", share)
        lines.append(f"| {share * 100:.0f} % | {arrived} | {travel} | {loss} | "
                     f"{net['paper5'][i]} |")
    return lines


def verdict5(metrics, seeds):
    lines = ["| network | requested travel s at 15 %: static / sumo-rerouting / bayes / "
             "bayes+coord | bayes+coord below both | coordination's effect |", "|---" * 4 + "|"]
    for net in NETWORKS:
        if ("5", net["name"], "static", seeds[0], 0.15) not in metrics:
            continue
        g = {mode: group_mean(metrics, "5", net["name"], mode, seeds, "requested", "travel_time",
                              0.15) for mode, _ in TABLE5_MODES}
        below = g["bayes+coord"] < min(g["static"], g["sumo-rerouting"])
        lines.append(f"| {net['name']} | {g['static']:.1f} / {g['sumo-rerouting']:.1f} / "
                     f"{g['bayes']:.1f} / {g['bayes+coord']:.1f} | {'yes' if below else 'NO'} | "
                     f"{change(g['bayes+coord'], g['bayes']):+.1f} % |")
    return lines


def shell(command):
    try:
        return subprocess.run(command, capture_output=True, text=True, shell=True).stdout.strip()
    except OSError:
        return "?"


def machine():
    cpu = shell("grep -m1 'model name' /proc/cpuinfo | cut -d: -f2").strip()
    memory = shell("awk '/MemTotal/ {printf \"%.0f GiB\", $2 / 1048576}' /proc/meminfo")
    sumo = shell("sumo --version | head -1")
    return f"{cpu}, {os.cpu_count()} cores, {memory}; {platform.platform()}; {sumo}"


def chart(metrics, seeds, path):
    """Controlled time loss per network and mode (Table 3), requested travel time at 15 %
    (Table 5). Needs matplotlib (Debian's python3-matplotlib, /usr/bin/python3)."""
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("reproduce: no matplotlib here, no chart (run with /usr/bin/python3)", file=sys.stderr)
        return False
    names = [n["name"] for n in NETWORKS]
    fig, axes = plt.subplots(1, 2, figsize=(14, 4.8))
    for ax, table, modes, group, field, share, title in (
            (axes[0], "3", TABLE3_MODES, "controlled", "time_loss", None,
             "Table 3: controlled vehicles' mean time loss, 30 % controlled"),
            (axes[1], "5", TABLE5_MODES, "requested", "travel_time", 0.15,
             "Table 5: requested vehicles' mean travel time, 15 % requested")):
        width = 0.8 / len(modes)
        for i, (mode, _) in enumerate(modes):
            values = [group_mean(metrics, table, n, mode, seeds, group, field, share) for n in names]
            ax.bar([x + i * width for x in range(len(names))], values, width, label=mode)
        ax.set_xticks([x + 0.4 - width / 2 for x in range(len(names))], names)
        ax.set_ylabel("s")
        ax.set_title(title, fontsize=10)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    return True


def commit_text():
    commit = shell(f"git -C {shlex.quote(ROOT)} rev-parse --short HEAD")
    dirty = shell(f"git -C {shlex.quote(ROOT)} status --porcelain --untracked-files=no")
    return commit + (" (with uncommitted changes)" if dirty else "")


def run_commits(metrics):
    """The dynroute commits the runs' metrics.json name (provenance), with their counts, e.g.
    "70705f8 (288 runs)"; runs from before provenance was written count as "unknown"."""
    counts = {}
    for m in metrics.values():
        commit = (m.get("provenance") or {}).get("dynroute_commit", "unknown")
        counts[commit] = counts.get(commit, 0) + 1
    return ", ".join(f"{c} ({n} run{'s' if n != 1 else ''})" for c, n in sorted(counts.items()))


def remove_quietly(path):
    try:
        os.remove(path)
    except OSError:
        pass


def runs_note(runs_dir, name):
    """The wall times the invocations noted in runs_dir/name, in order, joined by "; then "."""
    try:
        with open(os.path.join(runs_dir, name)) as f:
            return "; then ".join(line.strip() for line in f if line.strip()) or "unknown"
    except OSError:
        return "unknown"


def seeds_text(seeds):
    """"301-310" for a run of consecutive seeds, else the seeds listed ("1, 2, 5"; "none")."""
    if not seeds:
        return "none"
    if len(seeds) > 2 and list(seeds) == list(range(seeds[0], seeds[0] + len(seeds))):
        return f"{seeds[0]}-{seeds[-1]}"
    return ", ".join(map(str, seeds))


def evaluation_section(metrics, evaluation_seeds):
    evaluation = evaluation_lines(metrics, evaluation_seeds)
    if not evaluation:
        return []
    return ["## Verdicts on the evaluation seeds (penetration 0.3)", "",
            f"Seeds {seeds_text(evaluation_seeds)} ({len(evaluation_seeds)}), on which no "
            "default was chosen: each seed's change "
            "of the mean time loss against SUMO's device (the same vehicles controlled in "
            "both), their mean and its 95 % t interval. The stronger device reroutes every "
            f"10 s on turn-split times with a signal penalty (`{shlex.join(STRONGER_DEVICE)}`): "
            "a sensitivity row; the target stays the default device.", ""] + evaluation + [""]


def targets_section(metrics, seeds, evaluation_seeds):
    """The evaluation seeds' verdicts, if run, then the tuning seeds' Table 3 summary."""
    out = evaluation_section(metrics, evaluation_seeds)
    return out + ["## Targets at penetration 0.3 (Table 3, the tuning seeds)", "",
                  "The change is that of the mean over every seed's arrived vehicles; beside it "
                  "each seed's own change, and their mean with its 95 % t interval (the seeds as "
                  "paired samples: the same vehicles controlled in both modes).", ""] + \
        summary3(metrics, seeds) + [""]


def overhead_section(metrics, seed):
    overhead = overhead_lines(metrics, seed)
    if not overhead:
        return []
    return ["## Controller overhead (Ingolstadt21)", "",
            f"Seed {seed}: static, bayes and bayes+coord one run at a time, "
            f"{OVERHEAD_ROUNDS} rounds in turn at each penetration, after the tables' runs; "
            "each round's run against the same round's static run (this VM's speed drifts, "
            "see the script's docstring).", ""] + overhead + [""]


def coordination_section(metrics, seeds):
    lines = coordination_lines(metrics, seeds)
    if not lines:
        return []
    return ["## Coordination on against off (evaluation seeds)", "",
            "Bayes with the coordinator's ledger (`--coordination on`) against without it, at "
            "penetrations where many vehicles are routed: each seed's change of all vehicles' "
            "mean time loss, their mean and its 95 % t interval. The traffic issue's target: at "
            "1.0, -5 % or lower on at least three networks and above +1 % on none.", ""] + \
        lines + [""]


def write_doc(metrics, seeds, args, jobs, path):
    written_at = commit_text()  # (before the chart changes the tree)
    png = os.path.splitext(path)[0] + ".png"
    has_chart = chart(metrics, seeds, png)
    out = ["# dynroute in SUMO: the paper's experiments, measured", "",
           "<!-- generated by examples/sumo/reproduce.py: edit the script, not this page -->", "",
           f"Written by `examples/sumo/reproduce.py` at commit {written_at}, "
           f"{time.strftime('%Y-%m-%d')}, from {len(metrics)} runs ({len(jobs)} planned, then the "
           f"overhead rounds) by a dynroute-sumo built at {run_commits(metrics)}; tuning seeds "
           f"{seeds_text(seeds)}, evaluation seeds {seeds_text(args.evaluation_seeds)}.",
           f"Machine: {machine()}. Wall time of the runs: {runs_note(args.runs, 'elapsed.txt')}; "
           f"of the overhead runs: {runs_note(args.runs, 'elapsed-overhead.txt')}.",
           "",
           "The command (then `--report-only` rewrites this page from the runs):", "",
           "```", f"/usr/bin/python3 examples/sumo/reproduce.py {args.data_dir} --jobs {args.jobs}"
           + ("" if seeds == [1, 2, 3] else " --seeds " + " ".join(map(str, seeds)))
           + ("" if args.evaluation_seeds == EVALUATION_SEEDS else
              " --evaluation-seeds " + " ".join(map(str, args.evaluation_seeds)))
           + ("" if os.path.abspath(args.doc) == os.path.join(ROOT, "docs", "results.md") else
              f" --doc {os.path.relpath(args.doc, ROOT)}"),
           "```", "", "Each run is one command line, for example:", "", "```",
           shlex.join(jobs[0]["argv"]), shlex.join(jobs[-1]["argv"]), "```", "",
           "Means over the seeds' arrived vehicles; travel time = duration + departure delay. "
           "SUMO's rerouting device runs every 60 s for exactly the controlled vehicles. The "
           "paper's figures come from its own SUMO set-up and cannot be reproduced exactly "
           "(../shared/notes/SUMO.md); they stand beside ours for reference only.", ""]
    if has_chart:
        out += [f"![results]({os.path.basename(png)})", ""]
    out += targets_section(metrics, seeds, args.evaluation_seeds)
    headroom = headroom_lines(jobs, seeds)
    if headroom:
        out += ["### Room for routing", "",
                "Route choice can only help a vehicle that has a choice. Controlled vehicles of the "
                "bayes runs (all seeds) with at least one decision whose second-best candidate was "
                f"predicted at most {CLOSE_ALTERNATIVE:g} x the best's time; the share of the "
                "device's controlled time loss that those same vehicles lost under it; the cut in "
                "their time loss that would bring the controlled total 15 % below the device's "
                "with nothing gained elsewhere; and what bayes did for them.", ""] + headroom + [""]
    out += overhead_section(metrics, seeds[0])
    out += coordination_section(metrics, args.evaluation_seeds)
    out += ["## Request experiment at 15 % (Table 5)", ""] + verdict5(metrics, seeds) + [""]
    out += ["What the figures mean, where a target is missed and what we learnt: "
            "[results-discussion.md](results-discussion.md).", ""]
    out += maps_section(jobs, seeds[0], path)
    out += ["## Table 3 by network", ""]
    for net in NETWORKS:
        out += [f"### {net['name']}", ""] + table3_rows(metrics, net["name"], seeds) + [""]
    out += ["## Table 5 by network", "",
            "Only the requested vehicles are controlled (penetration 0); `requested` counts those "
            "of the bayes+coord runs that arrived.", ""]
    for net in NETWORKS:
        out += [f"### {net['name']}: {net['od'][0]} -> {net['od'][1]}", ""] + table5_rows(
            metrics, net, seeds) + [""]
    for begin, end in (SOAK, STRESS):
        out += kept_section(path, begin, end)
    with open(path, "w") as f:
        f.write("\n".join(out))
    print(f"reproduce: wrote {path}", file=sys.stderr)


def load_edge_map():
    """examples/sumo/edge_map.py, beside this script, as a module."""
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "edge_map.py")
    spec = importlib.util.spec_from_file_location("edge_map", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def maps_section(jobs, seed, page):
    """For each network, the map of seed's bayes run against the device's (edge_map.py), drawn
    into PAGE-maps/NETWORK.png beside the page, with its five edges that differ most. A network
    whose runs cannot be mapped says why; no map at all, no section."""
    edge_map = load_edge_map()
    outs = {job["key"]: job["out"] for job in jobs}
    folder = os.path.splitext(page)[0] + "-maps"
    lines, drawn = [], 0
    for net in NETWORKS:
        device, bayes = (outs.get(("3", net["name"], mode, seed, None))
                         for mode in ("sumo-rerouting", "bayes"))
        if not device or not bayes:
            continue
        png = os.path.join(folder, slug(net["name"]) + ".png")
        os.makedirs(folder, exist_ok=True)
        try:
            table = edge_map.edge_map(device, bayes, png, top=5)
        except (edge_map.InputError, ImportError, ValueError) as e:  # (no matplotlib, a bad shape)
            lines += [f"### {net['name']}", "", f"No map: {e}.", ""]
            continue
        drawn += 1
        picture = os.path.relpath(png, os.path.dirname(os.path.abspath(page)))
        lines += [f"### {net['name']}", "", f"![{net['name']}]({picture})", ""] + table + [""]
    if drawn == 0:
        return []
    return [f"## Where time is won and lost (seed {seed}, bayes against the device)", "",
            "Each edge coloured by the vehicle-seconds all vehicles spent on it in the bayes run "
            "minus the device's run (red: more under bayes), from SUMO's vehroutes.xml; the dots "
            "are where bayes decided (`dynroute-sumo compare DEVICE BAYES --map FILE`).", ""] + \
        lines


# The sections other scripts write into the page (soak.py, stress.py), kept as they are.
SOAK = ("<!-- soak: written by examples/sumo/soak.py -->", "<!-- /soak -->")
STRESS = ("<!-- stress: written by examples/sumo/stress.py -->", "<!-- /stress -->")


def kept_section(path, begin, end):
    """The section between begin and end that another script wrote into the page, as it is."""
    try:
        with open(path) as f:
            text = f.read()
    except OSError:
        return []
    if begin not in text or end not in text:
        return []
    return [text[text.index(begin):text.index(end) + len(end)], ""]


def write_section(doc, begin, end, lines, who):
    """Replaces the section between begin and end of the page (or appends it) with lines."""
    text = open(doc).read() if os.path.exists(doc) else ""
    block = "\n".join(lines)
    if begin in text and end in text:
        text = text[:text.index(begin)] + block + text[text.index(end) + len(end):]
    else:
        text = text.rstrip("\n") + "\n\n" + block + "\n"
    with open(doc, "w") as f:
        f.write(text)
    print(f"{who}: wrote its section of {doc}", file=sys.stderr)


def default_sim():
    for build in ("demo", "werror", "release"):
        candidate = os.path.join(ROOT, "build", build, "examples", "dynroute-sumo")
        if os.path.exists(candidate):
            return candidate
    return "dynroute-sumo"


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("data_dir", help="../shared/data")
    parser.add_argument("--sim", default=default_sim(), help="the dynroute-sumo binary")
    parser.add_argument("--runs", default=os.path.join(ROOT, "build", "reproduce"),
                        help="where the runs' output directories go")
    parser.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3],
                        help="the tuning seeds of Tables 3 and 5 (default 1 2 3)")
    parser.add_argument("--evaluation-seeds", type=int, nargs="*", default=EVALUATION_SEEDS,
                        help="the seeds of the verdicts: bayes against the device, and "
                             "coordination on against off (default 301-310; none: neither)")
    parser.add_argument("--jobs", type=int, default=2, help="runs at a time (default 2)")
    parser.add_argument("--emit-jobs", metavar="FILE", help="write the command lines, run nothing")
    parser.add_argument("--report-only", action="store_true", help="only write the doc")
    parser.add_argument("--force", action="store_true", help="rerun runs already done")
    parser.add_argument("--doc", default=os.path.join(ROOT, "docs", "results.md"))
    args = parser.parse_args()
    for net in NETWORKS:
        cfg = os.path.join(args.data_dir, net["cfg"])
        if not os.path.exists(cfg):
            sys.exit(f"reproduce: {cfg} is missing (DATA_DIR is ../shared/data)")
    jobs = plan(os.path.abspath(args.data_dir), os.path.abspath(args.runs), args.sim, args.seeds)
    jobs += plan_evaluation(os.path.abspath(args.data_dir), os.path.abspath(args.runs), args.sim,
                            args.evaluation_seeds)
    jobs += plan_coordination(os.path.abspath(args.data_dir), os.path.abspath(args.runs),
                              args.sim, args.evaluation_seeds)
    alone = plan_overhead(os.path.abspath(args.data_dir), os.path.abspath(args.runs), args.sim,
                          args.seeds[0])
    if args.emit_jobs:
        for path, lines in ((args.emit_jobs, jobs), (args.emit_jobs + ".serial", alone)):
            with open(path, "w") as f:
                f.writelines(shlex.join(j["argv"]) + "\n" for j in lines)
        print(f"reproduce: {len(jobs)} command lines in {args.emit_jobs}, {len(alone)} to run in "
              f"order, one at a time, on an otherwise idle machine in {args.emit_jobs}.serial",
              file=sys.stderr)
        return 0
    failed = []
    if not args.report_only:
        if args.force:  # every run again, and its wall times noted afresh
            for path in ([os.path.join(args.runs, n) for n in ("elapsed.txt", "elapsed-overhead.txt")]
                         + [os.path.join(j["out"], "metrics.json") for j in jobs + alone]):
                remove_quietly(path)
        os.makedirs(args.runs, exist_ok=True)
        failed = []
        for runs, workers, elapsed in ((jobs, args.jobs, "elapsed.txt"),
                                       (alone, 1, "elapsed-overhead.txt")):
            if not all(finished(j) for j in runs):  # (the overhead runs one at a time)
                failed += run_all(runs, workers, os.path.join(args.runs, elapsed))
    write_doc(load_metrics(jobs + alone), args.seeds, args, jobs, args.doc)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
