#!/usr/bin/env python3
"""The navigator in a Python libsumo loop against dynroute-sumo, wall time, in one run.

Both run the same bayes run (the same options; the Python loop is examples/python/traci_loop.py's
with libsumo); rounds alternate tool and Python, and the table gives each side's median wall time
of the rounds, their spread, and the ratio. The Python run's decisions must be the tool's (it
checks decisions.jsonl and outcomes.jsonl), or the timing compares different work.

    PYTHONPATH=build/werror/python python3 bench/python_navigator.py --build build/werror \
        --sumocfg ../shared/data/resco/ingolstadt21/ingolstadt21.sumocfg [--rounds 3]
"""

import argparse
import pathlib
import statistics
import subprocess
import sys
import tempfile
import time

import libsumo

import dynroute

LOOP_OPTIONS = dict(policy="bayes", penetration=0.3, seed=1)


def tool_wall_s(tool, cfg, out):
    start = time.perf_counter()
    subprocess.run([str(tool), "--sumocfg", str(cfg), "--policy", "bayes", "--penetration", "0.3",
                    "--seed", "1", "--out", str(out)], check=True, capture_output=True)
    return time.perf_counter() - start


def python_wall_s(cfg, out):
    start = time.perf_counter()
    nav = dynroute.sumo.Navigator(libsumo, cfg, out=out, **LOOP_OPTIONS)
    libsumo.start(["sumo"] + nav.sumo_args())
    while not nav.finished:
        libsumo.simulationStep()
        nav.step()
    libsumo.close()
    nav.close()
    return time.perf_counter() - start


def commit():
    done = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True)
    return done.stdout.strip() or "unknown"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", default="build/werror")
    ap.add_argument("--sumocfg", required=True)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--out", help="also write the table to this markdown file")
    args = ap.parse_args()
    tool = pathlib.Path(args.build) / "examples" / "dynroute-sumo"
    work = pathlib.Path(tempfile.mkdtemp(prefix="python_navigator_"))
    tool_s, py_s = [], []
    for r in range(args.rounds):
        tool_s.append(tool_wall_s(tool, args.sumocfg, work / f"tool{r}"))
        py_s.append(python_wall_s(args.sumocfg, str(work / f"py{r}")))
        for name in ("decisions.jsonl", "outcomes.jsonl"):
            if (work / f"tool{r}" / name).read_bytes() != (work / f"py{r}" / name).read_bytes():
                sys.exit(f"round {r + 1}: the Python run's {name} differs from the tool's")
        print(f"round {r + 1}/{args.rounds}: tool {tool_s[-1]:.1f} s, Python {py_s[-1]:.1f} s",
              file=sys.stderr, flush=True)
    t, p = statistics.median(tool_s), statistics.median(py_s)
    text = "\n".join([
        f"# The navigator from Python (bench/python_navigator.py, commit {commit()})",
        "",
        f"`{pathlib.Path(args.sumocfg).name}`, bayes, penetration 0.3, seed 1; wall seconds, "
        f"median of {args.rounds} alternating rounds [min, max]; the decisions and their outcomes "
        "identical.",
        "",
        "| dynroute-sumo (libsumo) | Python loop (libsumo module) | Python / tool |",
        "|---|---|---|",
        f"| {t:.1f} [{min(tool_s):.1f}, {max(tool_s):.1f}] | {p:.1f} [{min(py_s):.1f}, "
        f"{max(py_s):.1f}] | {p / t:.3f} |",
        "",
    ])
    print(text)
    if args.out:
        pathlib.Path(args.out).write_text(text)


if __name__ == "__main__":
    main()
