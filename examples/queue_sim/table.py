#!/usr/bin/env python3
"""Runs dynroute-queue-sim on Grid 4x4 and Ingolstadt21 for every policy, with coordination off and
on, at penetration 0.3 and (bayes) 1.0, and prints the README's markdown table with the commit.

    examples/queue_sim/table.py [--build build/werror] [--shared ../shared] [--seed 1]
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor

NETS = {
    "Grid 4x4": ("data/resco/grid4x4/grid4x4.net.xml", "data/resco/grid4x4/grid4x4_1.rou.xml"),
    "Ingolstadt21": ("data/resco/ingolstadt21/ingolstadt21.net.xml",
                     "data/resco/ingolstadt21/ingolstadt21.rou.xml"),
}
RUNS = [("none", "off", 0.3), ("argmin", "off", 0.3), ("argmin", "on", 0.3), ("bayes", "off", 0.3),
        ("bayes", "on", 0.3), ("none", "off", 1.0), ("bayes", "off", 1.0), ("bayes", "on", 1.0)]


def run_one(args, net_name, policy, coordination, penetration, out_dir):
    net, routes = NETS[net_name]
    out = os.path.join(out_dir, f"{net_name.replace(' ', '_')}-{policy}-{coordination}-{penetration}")
    command = [os.path.join(args.build, "examples", "dynroute-queue-sim"),
               "--net", os.path.join(args.shared, net), "--routes", os.path.join(args.shared, routes),
               "--policy", policy, "--coordination", coordination,
               "--penetration", str(penetration), "--seed", str(args.seed), "--out", out]
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    with open(os.path.join(out, "metrics.json")) as f:
        return json.load(f)


def row(net_name, policy, coordination, penetration, m):
    g = m["groups"]
    cells = [net_name, f"{penetration:g}", policy, "-" if policy == "none" else coordination,
             f'{g["all"]["travel_time"]:.1f} / {g["all"]["time_loss"]:.1f}',
             f'{g["controlled"]["travel_time"]:.1f} / {g["controlled"]["time_loss"]:.1f}',
             f'{g["uncontrolled"]["time_loss"]:.1f}' if g["uncontrolled"]["count"] else "-",
             f'{g["all"]["arrived"]} / {g["all"]["count"]}',
             str(m["decisions"]["count"])]
    return "| " + " | ".join(cells) + " |"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--build", default="build/werror")
    parser.add_argument("--shared", default=os.path.join("..", "shared"))
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                            text=True, check=True).stdout.strip()
    jobs = [(n, p, c, share) for n in NETS for p, c, share in RUNS]
    with tempfile.TemporaryDirectory() as out_dir, ThreadPoolExecutor(max_workers=2) as pool:
        futures = [pool.submit(run_one, args, *job, out_dir) for job in jobs]
        results = []
        for i, future in enumerate(futures, 1):
            results.append(future.result())
            print(f"table: {i}/{len(jobs)} runs done", file=sys.stderr)
    print(f"Seed {args.seed}, commit {commit}:\n")
    print("| net | penetration | policy | coordination | all: travel / time loss (s) | "
          "controlled: travel / time loss (s) | uncontrolled: time loss (s) | arrived | decisions |")
    print("|---|---|---|---|---|---|---|---|---|")
    for job, m in zip(jobs, results):
        print(row(*job, m))


if __name__ == "__main__":
    main()
