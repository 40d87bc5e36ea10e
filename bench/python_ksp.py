#!/usr/bin/env python3
"""k shortest paths from Python against the same C++ call, in one run.

The C++ side is `dynroute-ksp --grid RxC --repeat N --random-pairs SEED --json` (its per-query
median, query objects reused, timed inside the process); the Python side makes the same graph
(dynroute.grid), the same pairs (dynroute.random_reachable_pairs, the same seed) and times each
KShortestPaths.paths / Alternatives.paths call with time.perf_counter, results converted to
Python objects included. Rounds alternate C++ and Python; the table gives the median of the
rounds' medians and the ratio Python / C++.

    PYTHONPATH=build/werror/python python3 bench/python_ksp.py --build build/werror \
        [--rounds 5] [--out bench/PYTHON_RESULTS.md]
"""

import argparse
import json
import pathlib
import platform
import statistics
import subprocess
import sys
import time

import dynroute


def cxx_median_us(tool, grid, k, algorithm, pairs, seed):
    out = subprocess.run(
        [str(tool), "--grid", grid, "-k", str(k), "--algorithm", algorithm, "--repeat",
         str(pairs), "--random-pairs", str(seed), "--json"],
        check=True, capture_output=True, text=True).stdout
    report = json.loads(out)["repeat"]
    return report["median_us"], report["paths"]


def python_median_us(query, pairs):
    query(*pairs[0])  # the scratch grows to its size once, as in dynroute-ksp
    times, paths = [], 0
    for s, t in pairs:
        start = time.perf_counter()
        found = query(s, t)
        times.append((time.perf_counter() - start) * 1e6)
        paths += len(found)
    return statistics.median(times), paths


def queries(graph, k):
    ksp, alt = dynroute.KShortestPaths(graph), dynroute.Alternatives(graph)
    return {
        "exact": lambda s, t: ksp.paths(s, t, k),
        "esx": lambda s, t: alt.paths(s, t, k=k, method="esx").paths,
    }


def commit():
    try:
        return subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                              text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", default="build/werror", help="the CMake build folder")
    ap.add_argument("--grid", default="300x300")
    ap.add_argument("--pairs", type=int, default=100)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--out", help="also write the table to this markdown file")
    args = ap.parse_args()
    tool = pathlib.Path(args.build) / "examples" / "dynroute-ksp"
    if not tool.exists():
        sys.exit(f"python_ksp.py: {tool} not found; build the examples first")
    rows_, cols_ = (int(x) for x in args.grid.split("x"))
    graph = dynroute.grid(rows_, cols_)
    pairs = [tuple(p) for p in dynroute.random_reachable_pairs(graph, args.pairs, args.seed)
             .tolist()]
    cases = [("exact", 10), ("esx", 3)]
    rows = []
    for algorithm, k in cases:
        query = queries(graph, k)[algorithm]
        cxx, py = [], []
        for round_ in range(args.rounds):
            c_us, c_paths = cxx_median_us(tool, args.grid, k, algorithm, args.pairs, args.seed)
            p_us, p_paths = python_median_us(query, pairs)
            if c_paths != p_paths:
                sys.exit(f"{algorithm}: C++ found {c_paths} paths, Python {p_paths}: not the "
                         "same queries")
            cxx.append(c_us)
            py.append(p_us)
            print(f"{algorithm} k={k} round {round_ + 1}/{args.rounds}: C++ {c_us:.0f} us, "
                  f"Python {p_us:.0f} us", file=sys.stderr, flush=True)
        c, p = statistics.median(cxx), statistics.median(py)
        rows.append((algorithm, k, c, min(cxx), max(cxx), p, min(py), max(py), p / c))
    lines = [
        f"# k shortest paths from Python (bench/python_ksp.py, commit {commit()})",
        "",
        f"{args.grid} grid, {args.pairs} random reachable pairs (seed {args.seed}), per-query "
        f"median in microseconds, median of {args.rounds} alternating rounds [min, max]; "
        f"{platform.python_implementation()} {platform.python_version()}.",
        "",
        "| query | k | C++ (dynroute-ksp) | Python (dynroute) | Python / C++ |",
        "|---|---|---|---|---|",
    ]
    for algorithm, k, c, c_lo, c_hi, p, p_lo, p_hi, ratio in rows:
        lines.append(f"| {algorithm} | {k} | {c:.0f} [{c_lo:.0f}, {c_hi:.0f}] | "
                     f"{p:.0f} [{p_lo:.0f}, {p_hi:.0f}] | {ratio:.3f} |")
    text = "\n".join(lines) + "\n"
    print(text)
    if args.out:
        pathlib.Path(args.out).write_text(text)


if __name__ == "__main__":
    main()
