#!/usr/bin/env python3
"""examples/sumo/reproduce.py's room-for-routing table on hand-made runs (no SUMO): which vehicles
count as offered a close alternative, their share of the device's time loss, the cut -15 % needs
and bayes on them, each against figures worked out by hand; a missing run leaves the table out.

    reproduce_report.py REPRODUCE_PY WORK_DIR
"""
import importlib.util
import json
import os
import shutil
import sys


def check(condition, message):
    if not condition:
        sys.exit("FAILED: " + message)


def write_run(path, losses, controlled=None, decisions=None):
    """A run directory: tripinfo.xml with these time losses, metrics.json's controlled group (count,
    arrived, mean time loss) and decisions.jsonl (vehicle, candidates' expected times)."""
    os.makedirs(path, exist_ok=True)
    with open(os.path.join(path, "tripinfo.xml"), "w") as f:
        f.write("<tripinfos>\n")
        for vehicle, loss in losses.items():
            f.write(f'  <tripinfo id="{vehicle}" timeLoss="{loss}" duration="1"/>\n')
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


def main():
    spec = importlib.util.spec_from_file_location("reproduce", sys.argv[1])
    reproduce = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(reproduce)
    work = sys.argv[2]
    shutil.rmtree(work, ignore_errors=True)
    jobs = []
    for mode in ("bayes", "sumo-rerouting"):
        for seed in (1, 2):
            jobs.append({"key": ("3", "Cologne3", mode, seed, None),
                         "out": os.path.join(work, f"{mode}-s{seed}")})
    # Seed 1: a has a close alternative (12 <= 1.25 x 10) in one of its two decisions; b's second
    # best is 13 > 12.5; c had one candidate; d is uncontrolled. e decided but never arrived
    # under the device: it counts as offered, but not in the sums.
    write_run(jobs[0]["out"], {"a": 15, "b": 30, "c": 50, "e": 5},
              decisions=[("a", [20, 40]), ("a", [10, 12]), ("b", [10, 13]), ("c", [10]),
                         ("e", [10, 11])])
    write_run(jobs[2]["out"], {"a": 20, "b": 30, "c": 50, "d": 100}, controlled=(4, 3, 100))
    # Seed 2: f ties (12.5 = 1.25 x 10, close), g is not offered one.
    write_run(jobs[1]["out"], {"f": 44, "g": 10}, decisions=[("f", [12.5, 10]), ("g", [1, 2])])
    write_run(jobs[3]["out"], {"f": 40, "g": 20}, controlled=(2, 2, 60))
    lines = reproduce.headroom_lines(jobs, [1, 2])
    # Controlled 4 + 2; offered a, e, f; device time loss 100 + 60 = 160, of it a's 20 and f's 40
    # (37.5 %); -15 % of 160 is 24 s, 40 % of their 60 s; bayes gave them 15 + 44 = 59 s (-1.7 %).
    want = "| Cologne3 | 6 | 3 (50 %) | 38 % | 40 % | -2 % |"
    check(len(lines) == 3 and lines[2] == want, "table:\n" + "\n".join(lines) + "\nwant " + want)
    row = reproduce.headroom_row("Cologne3", [1, 2], lambda net, mode, seed: os.path.join(
        work, f"{mode}-s{seed}"))
    check(row[:2] == (6, 3), f"counts {row[:2]}")
    check(abs(row[2] - 37.5) < 1e-9 and abs(row[3] - 40.0) < 1e-9, f"shares {row[2:4]}")
    check(abs(row[4] - 100 * (59 - 60) / 60) < 1e-9, f"bayes on them {row[4]}")
    os.remove(os.path.join(jobs[3]["out"], "tripinfo.xml"))
    check(reproduce.headroom_lines(jobs, [1, 2]) == [], "a missing run must leave the table out")
    print("reproduce_report: ok")


if __name__ == "__main__":
    main()
