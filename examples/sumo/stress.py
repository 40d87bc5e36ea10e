#!/usr/bin/env python3
"""The stress corpus: dynroute-sumo where SUMO's scenarios are hardest, judged against SUMO's own
rerouting device, written up as the stress section of docs/results.md.

Scenarios: Bad Hersfeld's real town net (../shared) with randomTrips demand at two levels (made
here, seeds 11 and 12, the commands in the doc); the paper's five networks with SUMO's --scale 1.5
and 2 (saturated); RESCO cologne1 and ingolstadt1 (one road each way: robustness only). Each at
penetration 0.3 and 1.0, seeds 1-3, in the modes static, sumo-rerouting, bayes and bayes with
coordination.

    stress.py DATA_DIR [--jobs N]          run what is not done yet, N at a time, then the report
    stress.py DATA_DIR --emit-jobs FILE    only write the command lines (after making the demand)
    stress.py DATA_DIR --report-only       the report from the runs' metrics.json
    --only REGEX                           the runs whose "scenario/mode/pPENETRATION/sSEED" match

The verdict of a scenario (its seeds paired with the device's): every run complete; vehicles
released fewer than 0.1 % of the controlled; controlled arrivals at least the device's; controlled
mean time loss at most the device's; uncontrolled at most +2 %. Robustness-only scenarios are
judged on the first two. A miss is "within the seeds' spread" where each criterion missed is still
met by some seed on its own (not necessarily the same seed for each), "beyond" it (a plain miss)
where every seed misses the same criterion.
"""
import argparse
import os
import re
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
from reproduce import (NETWORKS, change, commit_text, default_sim, finished,  # noqa: E402
                       load_metrics, machine, mean, released_total, run_all, run_commits,
                       write_section)

BEGIN, END = "<!-- stress: written by examples/sumo/stress.py -->", "<!-- /stress -->"
MODES = [("static", []), ("sumo-rerouting", []), ("bayes", []),
         ("bayes+coord", ["--coordination", "on"])]
PENETRATIONS = [0.3, 1.0]
SEEDS = [1, 2, 3]
BAD_HERSFELD = "roadgraphs/sumo_badhersfeld/osm_edited.net.xml.gz"
# randomTrips' period (s between departures) and seed per demand level.
DEMAND_LEVELS = [("light", 0.9, 11), ("heavy", 0.64, 12)]
MAX_RELEASED_SHARE, MAX_UNCONTROLLED_CHANGE = 0.001, 2.0


def bad_hersfeld_commands(data_dir, folder, period, seed):
    net = os.path.join(data_dir, BAD_HERSFELD)
    tool = os.path.join(os.environ.get("SUMO_HOME", "/usr/share/sumo"), "tools", "randomTrips.py")
    return [["python3", tool, "-n", net, "-b", "0", "-e", "3600", "-p", str(period), "--seed",
             str(seed), "--validate", "--vehicle-class", "passenger",
             "-o", os.path.join(folder, "trips.xml"),
             "--route-file", os.path.join(folder, "routes.rou.xml")]]


def make_demand(data_dir, runs_dir, jobs):
    """Bad Hersfeld's demand for the levels some job runs."""
    for level, period, seed in DEMAND_LEVELS:
        if any(j["key"][0] == f"Bad Hersfeld {level}" for j in jobs):
            make_bad_hersfeld(data_dir, runs_dir, level, period, seed)


def make_bad_hersfeld(data_dir, runs_dir, level, period, seed):
    """The scenario's configuration, its demand made once (randomTrips is deterministic)."""
    folder = os.path.join(runs_dir, "scenarios", f"badhersfeld-{level}")
    cfg = os.path.join(folder, "badhersfeld.sumocfg")
    if os.path.exists(cfg):
        return cfg
    os.makedirs(folder, exist_ok=True)
    env = {**os.environ, "SUMO_HOME": os.environ.get("SUMO_HOME", "/usr/share/sumo")}
    for command in bad_hersfeld_commands(data_dir, folder, period, seed):
        result = subprocess.run(command, capture_output=True, text=True, env=env)
        if result.returncode != 0:
            sys.exit(f"stress: {' '.join(command)}: exit {result.returncode}\n{result.stderr}")
    with open(cfg, "w") as f:
        f.write(f'<configuration>\n  <input>\n    <net-file value="{os.path.join(data_dir, BAD_HERSFELD)}"/>'
                f'\n    <route-files value="trips.xml"/>\n  </input>\n'
                f'  <time><begin value="0"/><end value="3600"/></time>\n</configuration>\n')
    return cfg


def scenarios(data_dir, runs_dir):
    """(name, configuration, extra options, route choice) of every scenario."""
    out = []
    for level, _, _ in DEMAND_LEVELS:
        cfg = os.path.join(runs_dir, "scenarios", f"badhersfeld-{level}", "badhersfeld.sumocfg")
        out.append((f"Bad Hersfeld {level}", cfg, [], True))
    for net in NETWORKS:
        for scale in ("1.5", "2"):
            out.append((f"{net['name']} x{scale}", os.path.join(data_dir, net["cfg"]),
                        [*net["extra"], "--sumo-arg=--scale", f"--sumo-arg={scale}"], True))
    for name in ("cologne1", "ingolstadt1"):
        out.append((f"RESCO {name}", os.path.join(data_dir, "resco", name, f"{name}.sumocfg"), [],
                    False))
    return out


def slug(text):
    return re.sub(r"[^a-z0-9.]+", "-", text.lower()).strip("-")


def plan(corpus, runs_dir, sim, seeds, only):
    jobs = []
    for name, cfg, extra, _ in corpus:
        for penetration in PENETRATIONS:
            for seed in seeds:
                for mode, options in MODES:
                    tag = f"{slug(name)}/{slug(mode)}/p{penetration}/s{seed}"
                    if only and not re.search(only, tag):
                        continue
                    argv = [sim, "--sumocfg", cfg, *extra, "--policy", mode.split("+")[0],
                            *options, "--penetration", str(penetration), "--seed", str(seed),
                            "--out", os.path.join(runs_dir, tag)]
                    jobs.append({"key": (name, mode, penetration, seed), "out": argv[-1],
                                 "argv": argv})
    return jobs


def seed_changes(pairs, group):
    """Per seed pair (ours, device): the group's time-loss change, % (nan: no such vehicles)."""
    return [change(a["groups"][group]["time_loss"], b["groups"][group]["time_loss"])
            for a, b in pairs]


def judged(pairs, c_change, u_change):
    """The route-choice criteria's verdicts: for each, (met by the seeds together, met by at least
    one seed on its own): controlled arrivals, controlled time loss, uncontrolled time loss."""
    arrived = [a["groups"]["controlled"]["arrived"] >= b["groups"]["controlled"]["arrived"]
               for a, b in pairs]
    within = lambda x: x != x or x <= MAX_UNCONTROLLED_CHANGE  # (nan: none uncontrolled)
    return [(all(arrived), any(arrived)),
            (c_change <= 0, any(x <= 0 for x in seed_changes(pairs, "controlled"))),
            (within(u_change), any(within(x) for x in seed_changes(pairs, "uncontrolled")))]


def verdict(metrics, name, penetration, seeds, route_choice, mode="bayes"):
    """(row cells, verdict) of one scenario at one penetration, bayes against the device. The
    verdict is "met", "missed" or, where every criterion missed is met by at least one seed on its
    own, "within spread" (the miss is inside the seeds' spread)."""
    runs = {m: [metrics.get((name, m, penetration, s)) for s in seeds] for m, _ in MODES}
    complete = sum(1 for m in runs for r in runs[m] if r and r.get("complete"))
    planned = len(MODES) * len(seeds)
    ours, device = runs[mode], runs["sumo-rerouting"]
    released = sum(released_total(r) for m in runs for r in runs[m] if r)
    controlled = sum(r["groups"]["controlled"]["count"] for m in runs for r in runs[m] if r)
    pairs = [(a, b) for a, b in zip(ours, device) if a and b]
    arrivals = lambda rs, g: sum(r["groups"][g]["arrived"] for r in rs)
    counts = lambda rs, g: sum(r["groups"][g]["count"] for r in rs)
    a_runs, d_runs = [a for a, _ in pairs], [b for _, b in pairs]
    loss = lambda rs, g: mean(r["groups"][g]["time_loss"] for r in rs)
    c_change = change(loss(a_runs, "controlled"), loss(d_runs, "controlled"))
    u_change = change(loss(a_runs, "uncontrolled"), loss(d_runs, "uncontrolled"))
    result = "met"
    if (complete != planned or released > MAX_RELEASED_SHARE * max(1, controlled)
            or (route_choice and len(pairs) != len(seeds))):
        result = "missed"
    elif route_choice:
        criteria = judged(pairs, c_change, u_change)
        if not all(together for together, _ in criteria):
            spread = all(together or alone for together, alone in criteria)
            result = "within spread" if spread else "missed"
    per_seed = lambda group: ", ".join(f"{x:+.0f}" for x in seed_changes(pairs, group))
    cells = [f"{complete}/{planned}", f"{released} of {controlled}",
             f"{arrivals(a_runs, 'controlled')}/{counts(a_runs, 'controlled')} "
             f"({arrivals(d_runs, 'controlled')}/{counts(d_runs, 'controlled')})",
             f"{c_change:+.1f} % ({per_seed('controlled')})",
             "none" if u_change != u_change else f"{u_change:+.1f} % ({per_seed('uncontrolled')})",
             ("missed, within the seeds' spread" if result == "within spread" else result)
             + ("" if route_choice else " (robustness only)")]
    return cells, result


def table(metrics, corpus, seeds):
    """The rows of the stress table, and the verdicts of its rows by scenario and penetration."""
    rows = ["| scenario | penetration | runs complete | released (of controlled) | bayes controlled "
            "arrived (device) | controlled time loss vs device (per seed) | uncontrolled vs device "
            "(per seed) | verdict |", "|---" * 8 + "|"]
    verdicts = {}
    for name, _, _, route_choice in corpus:
        for penetration in PENETRATIONS:
            if not any((name, m, penetration, s) in metrics for m, _ in MODES for s in seeds):
                continue
            cells, verdicts[(name, penetration)] = verdict(metrics, name, penetration, seeds,
                                                           route_choice)
            rows.append(f"| {name} | {penetration:g} | " + " | ".join(cells) + " |")
    return rows, verdicts


def overall(verdicts):
    """The section's one-line verdict."""
    missed = [f"{name} at {p:g}" for (name, p), v in verdicts.items() if v == "missed"]
    spread = [f"{name} at {p:g}" for (name, p), v in verdicts.items() if v == "within spread"]
    if missed:
        return "missed beyond the seeds' spread: " + "; ".join(missed)
    if spread:
        return "every miss is within the seeds' spread: " + "; ".join(spread)
    return "every scenario shown met"


def group_cells(runs, group):
    """arrived/count, not arrived, still waiting to be inserted, and teleports with their causes
    (from runs that logged them) of one group, summed over `runs`."""
    groups = [r["groups"][group] for r in runs]
    count = sum(g["count"] for g in groups)
    if count == 0:
        return ["none", "", "", ""]
    arrived = sum(g["arrived"] for g in groups)
    waiting = sum(g.get("waiting_to_insert") or 0 for g in groups)
    causes = {}
    for g in groups:
        for cause, n in (g.get("teleports_by_cause") or {}).items():
            causes[cause] = causes.get(cause, 0) + n
    named = [f"{cause.replace('_', ' ')} {n}" for cause, n in sorted(causes.items()) if n]
    unlogged = sum(g.get("teleports") or 0 for g in groups if g.get("teleports_by_cause") is None)
    if unlogged:  # (runs made before the causes were read, or by another simulator)
        named.append(f"{unlogged} not logged")
    named = ", ".join(named)
    teleports = sum(g.get("teleports") or 0 for g in groups)
    return [f"{arrived}/{count}", str(count - arrived - waiting), str(waiting),
            str(teleports) + (f" ({named})" if named else "")]


def harm_table(metrics, corpus, seeds):
    """Every mode's arrivals, vehicles left on the road or outside it, and teleports per group."""
    head = ["scenario", "penetration", "mode", "controlled arrived", "not arrived",
            "waiting to insert", "teleports (causes)", "uncontrolled arrived", "not arrived",
            "waiting to insert", "teleports (causes)"]
    rows = ["| " + " | ".join(head) + " |", "|---" * len(head) + "|"]
    for name, _, _, _ in corpus:
        for penetration in PENETRATIONS:
            for mode, _ in MODES:
                runs = [metrics[k] for k in ((name, mode, penetration, s) for s in seeds)
                        if k in metrics]
                if runs:
                    cells = group_cells(runs, "controlled") + group_cells(runs, "uncontrolled")
                    rows.append(f"| {name} | {penetration:g} | {mode} | " + " | ".join(cells) + " |")
    return rows


def section(metrics, corpus, seeds):
    rows, verdicts = table(metrics, corpus, seeds)
    missing = [name for name, _, _, _ in corpus
               if not any(key[0] == name for key in metrics)]
    demand = [" ".join(c) for level, period, seed in DEMAND_LEVELS for c in bad_hersfeld_commands(
        "DATA_DIR", f"RUNS/scenarios/badhersfeld-{level}", period, seed)]
    return [BEGIN, "", "## Stress corpus: saturated and real-town scenarios against the device", "",
            f"Written by `examples/sumo/stress.py` at commit {commit_text()}, "
            f"{time.strftime('%Y-%m-%d')}, on {machine()}, seeds {', '.join(map(str, seeds))}, "
            f"from {len(metrics)} runs; the dynroute-sumo that made them was built at "
            f"{run_commits(metrics)}. "
            "Bad Hersfeld's demand:", "", "```",
            *demand, "```", "", "Bayes against SUMO's rerouting device (period 60 s), the seeds "
            "paired; arrivals are sums over the seeds. The verdict needs every run complete, "
            f"released vehicles under {100 * MAX_RELEASED_SHARE:g} % of the controlled, at least "
            "the device's controlled arrivals, at most its controlled time loss and uncontrolled "
            f"at most +{MAX_UNCONTROLLED_CHANGE:g} %. A miss is within the seeds' spread where "
            "each criterion it misses is met by at least one seed on its own (the per-seed "
            "figures straddle the limit); beyond it where every seed misses the same "
            "one.", ""] + rows + [
            "", f"Verdict: {overall(verdicts)}"
            + (f"; not run yet: {', '.join(missing)}." if missing else "."), "",
            "### Where the vehicles ended, every mode", "",
            "Summed over the seeds: vehicles arrived of those in the demand, those still on the "
            "road when the run ended, those SUMO had not inserted yet, and the teleports, with "
            "SUMO's reasons where the run logged them (jam: no room ahead; yield: no gap to "
            "enter; wrong lane: no lane change to a lane that goes on; collision: SUMO removed a "
            "vehicle that collided; other: a reason not known to the reader).", "",
            "<details><summary>The table</summary>", "", *harm_table(metrics, corpus, seeds), "",
            "</details>", "", END]


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("data_dir")
    parser.add_argument("--sim", default=default_sim())
    parser.add_argument("--runs", default=os.path.join(ROOT, "build", "stress"))
    parser.add_argument("--seeds", type=int, nargs="+", default=SEEDS)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--only", help="a regex over scenario/mode/pPENETRATION/sSEED")
    parser.add_argument("--emit-jobs", metavar="FILE")
    parser.add_argument("--report-only", action="store_true")
    parser.add_argument("--doc", help="write the stress section of this page (docs/results.md)")
    args = parser.parse_args()
    data_dir, runs_dir = os.path.abspath(args.data_dir), os.path.abspath(args.runs)
    corpus = scenarios(data_dir, runs_dir)
    jobs = plan(corpus, runs_dir, args.sim, args.seeds, args.only)
    if not args.report_only:
        make_demand(data_dir, runs_dir, jobs)
    if args.emit_jobs:
        with open(args.emit_jobs, "w") as f:
            f.writelines(" ".join(j["argv"]) + "\n" for j in jobs)
        print(f"stress: {len(jobs)} command lines in {args.emit_jobs}", file=sys.stderr)
        return 0
    failed = []
    if not args.report_only and not all(finished(j) for j in jobs):
        os.makedirs(runs_dir, exist_ok=True)
        failed = run_all(jobs, args.jobs, os.path.join(runs_dir, "elapsed.txt"))
    metrics = load_metrics(jobs)
    print("\n".join(table(metrics, corpus, args.seeds)[0]))
    if args.doc:
        write_section(args.doc, BEGIN, END, section(metrics, corpus, args.seeds),
                      "stress")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
