#!/usr/bin/env python3
"""examples/sumo/stress.py's verdicts on hand-made runs (no SUMO), then one small case of the corpus
in SUMO (RESCO cologne1, static and bayes, seed 1, penetration 0.3; needs ../shared: skipped
without it, failed under CI=true).

A scenario meets its verdict with every run complete, at least the device's controlled arrivals,
no more controlled time loss and uncontrolled within +2 %; it misses with one vehicle fewer
arrived, with more released than 0.1 % of the controlled, or with a run incomplete; a miss that
some seed does not share is "within the seeds' spread", one every seed shares is not; a
robustness-only scenario is judged on completeness and releases alone.

    stress_report.py STRESS_PY SIM WORK_DIR SHARED_DIR
"""
import importlib.util
import json
import os
import shutil
import subprocess
import sys

SEEDS = [1, 2, 3]


def check(condition, message):
    if not condition:
        sys.exit("FAILED: " + message)


def run_metrics(loss, arrived=10, uncontrolled_loss=50, released=0, complete=True):
    group = lambda a, t: {"count": 10, "arrived": a, "time_loss": t}
    return {"complete": complete, "groups": {"controlled": group(arrived, loss),
                                             "uncontrolled": group(10, uncontrolled_loss)},
            "released": {"by_cause": {"inconsistent": released}}}


def fixture(stress, bayes_loss=80, **bayes):
    metrics = {}
    for mode, _ in stress.MODES:
        for seed in SEEDS:
            metrics[("X", mode, 0.3, seed)] = (run_metrics(bayes_loss, **bayes) if mode == "bayes"
                                               else run_metrics(100))
    return metrics


def verdicts(stress):
    met = lambda metrics, choice=True: stress.verdict(metrics, "X", 0.3, SEEDS, choice)
    cells, verdict = met(fixture(stress))
    check(verdict == "met" and cells[0] == "12/12" and cells[2] == "30/30 (30/30)" and
          cells[3] == "-20.0 % (-20, -20, -20)" and cells[4] == "+0.0 % (+0, +0, +0)",
          f"a clear gain must meet: {cells}")
    check(cells[5] == "met", f"its verdict cell: {cells[5]}")
    metrics = fixture(stress)
    metrics[("X", "bayes", 0.3, 2)] = run_metrics(80, arrived=9)
    cells, verdict = met(metrics)
    check(verdict == "within spread" and cells[5] == "missed, within the seeds' spread",
          f"one vehicle fewer arrived in one seed must miss within the spread: {verdict}")
    check(met(fixture(stress, arrived=9))[1] == "missed", "fewer arrived in every seed must miss")
    check(met(fixture(stress, uncontrolled_loss=52))[1] == "missed",
          "uncontrolled +4 % in every seed must miss")
    check(met(fixture(stress, bayes_loss=101))[1] == "missed",
          "more controlled time loss in every seed must miss")
    # Controlled time loss -20 %, +10 %, +30 % against the device: +6.7 % together, one seed
    # gains. Then the uncontrolled +60 % in every seed.
    metrics = fixture(stress)
    metrics[("X", "bayes", 0.3, 2)] = run_metrics(110)
    metrics[("X", "bayes", 0.3, 3)] = run_metrics(130)
    check(met(metrics)[1] == "within spread", "a loss some seed does not share is in the spread")
    for seed in SEEDS:
        metrics[("X", "bayes", 0.3, seed)]["groups"]["uncontrolled"]["time_loss"] = 80
    check(met(metrics)[1] == "missed", "no seed within +2 % for the uncontrolled must miss")
    # Each seed misses a different criterion (one fewer arrived; controlled +30 %; uncontrolled
    # +20 %): each criterion is still met by two seeds, so the miss is within the spread.
    metrics = fixture(stress)
    metrics[("X", "bayes", 0.3, 1)] = run_metrics(80, arrived=9)
    metrics[("X", "bayes", 0.3, 2)] = run_metrics(130)
    metrics[("X", "bayes", 0.3, 3)] = run_metrics(80, uncontrolled_loss=60)
    check(met(metrics)[1] == "within spread", "criteria are judged one by one over the seeds")
    # The controlled time loss is judged on the seeds' mean: -20, -20, +10 % is met.
    metrics = fixture(stress)
    metrics[("X", "bayes", 0.3, 3)] = run_metrics(110)
    check(met(metrics)[1] == "met", "a mean gain with one seed worse is met")
    check(met(fixture(stress, released=1))[1] == "missed", "3 of 120 controlled released must miss")
    metrics = fixture(stress, bayes_loss=150)
    check(met(metrics, choice=False)[1] == "met", "robustness only: time loss does not count")
    metrics[("X", "static", 0.3, 1)]["complete"] = False
    check(met(metrics, choice=False)[1] == "missed", "robustness only: an incomplete run must miss")
    both = {("X", 0.3): "within spread", ("Y", 1.0): "met"}
    check(stress.overall(both) == "every miss is within the seeds' spread: X at 0.3",
          f"the section's verdict: {stress.overall(both)}")
    both[("Y", 1.0)] = "missed"
    check(stress.overall(both) == "missed beyond the seeds' spread: Y at 1",
          f"the section's verdict: {stress.overall(both)}")
    check(stress.overall({("X", 0.3): "met"}) == "every scenario shown met", "all met")
    metrics = fixture(stress)
    metrics[("X", "bayes", 0.3, 2)] = run_metrics(80, arrived=7)
    metrics[("X", "bayes", 0.3, 2)]["groups"]["controlled"].update(
        waiting_to_insert=1, teleports=3, teleports_by_cause={"jam": 2, "yield": 1, "other": 0})
    rows = stress.harm_table(metrics, [("X", None, None, True)], SEEDS)
    bayes = [r for r in rows if r.startswith("| X | 0.3 | bayes |")]
    check(bayes == ["| X | 0.3 | bayes | 27/30 | 2 | 1 | 3 (jam 2, yield 1) | 30/30 | 0 | 0 | 0 |"],
          f"the harm table's bayes row: {bayes}")
    check(len(rows) == 2 + len(stress.MODES), f"the harm table has {len(rows)} rows")
    runs = [run_metrics(80), run_metrics(80)]
    runs[0]["groups"]["controlled"].update(teleports=2,
                                           teleports_by_cause={"yield": 1, "wrong_lane": 1})
    runs[1]["groups"]["controlled"].update(teleports=4, teleports_by_cause=None)
    runs[1]["groups"]["uncontrolled"]["count"] = runs[0]["groups"]["uncontrolled"]["count"] = 0
    cells = stress.group_cells(runs, "controlled")
    check(cells[3] == "6 (wrong lane 1, yield 1, 4 not logged)", f"teleports' causes: {cells}")
    cells = stress.group_cells(runs, "uncontrolled")
    check(cells == ["none", "", "", ""], f"a group without vehicles: {cells}")
    built = stress.run_commits({1: {"provenance": {"dynroute_commit": "b"}}, 2: {},
                                3: {"provenance": {"dynroute_commit": "a"}},
                                4: {"provenance": {"dynroute_commit": "b"}},
                                5: {"provenance": None}})
    check(built == "a (1 run), b (2 runs), unknown (2 runs)", f"the runs' commits: {built}")


def small_case(stress_py, sim, work, shared):
    cfg = os.path.join(shared, "data", "resco", "cologne1", "cologne1.sumocfg")
    if not os.path.exists(cfg):
        if os.environ.get("CI") == "true":
            sys.exit(f"FAILED: CI=true but the shared data is missing: {cfg}")
        print(f"SKIPPED: the small case needs the shared data ({cfg})")
        return
    doc = os.path.join(work, "results.md")
    result = subprocess.run([sys.executable, stress_py, os.path.join(shared, "data"), "--sim", sim,
                             "--runs", os.path.join(work, "runs"), "--only",
                             r"^resco-cologne1/(static|bayes)/p0.3/s1$", "--seeds", "1",
                             "--doc", doc], capture_output=True, text=True)
    check(result.returncode == 0, f"stress.py: exit {result.returncode}\n{result.stderr}")
    for mode in ("static", "bayes"):
        with open(os.path.join(work, "runs", "resco-cologne1", mode, "p0.3", "s1",
                               "metrics.json")) as f:
            run = json.load(f)
            check(run["complete"], f"cologne1 {mode}: not complete")
    with open(doc) as f:
        text = f.read()
    built = f"built at {run['provenance']['dynroute_commit']} (2 runs)"
    check(built in text, f"the stress section does not say '{built}':\n" + text)
    check("| RESCO cologne1 | 0.3 | bayes | " in text, "the harm table lacks cologne1's bayes row")
    check("| RESCO cologne1 | 0.3 | 2/4 |" in text and "<!-- /stress -->" in text,
          "the stress section lacks the cologne1 row:\n" + text)
    print("stress_report: the small case ran and was written up")


def main():
    stress_py, sim, work, shared = sys.argv[1:5]
    spec = importlib.util.spec_from_file_location("stress", stress_py)
    stress = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(stress)
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    verdicts(stress)
    print("stress_report: verdicts ok")
    small_case(stress_py, sim, work, shared)


if __name__ == "__main__":
    main()
