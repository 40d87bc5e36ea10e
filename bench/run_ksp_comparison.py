#!/usr/bin/env python3
"""Runs the k-shortest-paths comparison and writes bench/RESULTS.md and bench/ksp_time_vs_size.png.

    python3 bench/run_ksp_comparison.py [--build BUILD_DIR] [--cap SECONDS]

Runs, from one build: bench_ksp_exact (dynroute), bench_ksp_yen (textbook Yen on dynroute's
Dijkstra), bench_ksp_igraph (igraph 0.10 igraph_get_k_shortest_paths), bench_alternatives and
bench_dijkstra, on the instances of bench/support/ksp_instances.hpp, and bench_repeated_queries
(1,000 seeded random pairs per graph, query objects reused, per-query median and p95). Peers run once under a time
cap (reported "> cap"). Every system's cost list is checked against dynroute's on every instance it
finishes; a mismatch fails the script (exit 1). Google Benchmark's console output is the progress.
The chart needs matplotlib (Debian: python3-matplotlib; run with /usr/bin/python3).
"""
import argparse
import datetime
import json
import os
import platform
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


def run_bench(build, name, cap, extra=()):
    exe = os.path.join(build, "bench", "bench_" + name)
    if not os.path.exists(exe):
        sys.exit(f"run_ksp_comparison: {exe} not found; build the benchmarks first "
                 f"(cmake --build {build})")
    out = os.path.join(build, "bench", name + ".json")
    env = dict(os.environ, DYNROUTE_BENCH_CAP_S=str(cap))
    print(f"== {name}", flush=True)
    subprocess.run([exe, "--benchmark_out=" + out, "--benchmark_out_format=json", *extra],
                   env=env, check=True)
    with open(out) as f:
        return json.load(f)


def by_instance(report, family):
    """instance -> {"ms": median real time or None, "costs": [...], "error": str or None}"""
    rows = {}
    for b in report["benchmarks"]:
        name = b.get("run_name", b["name"])
        if not name.startswith(family + "/"):
            continue
        inst = name[len(family) + 1:].split("/")[0]
        if b.get("error_occurred"):
            rows[inst] = {"ms": None, "costs": None, "error": b.get("error_message", "error")}
            continue
        if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
            continue
        label = b.get("label", "")
        costs_text = label.split(" ")[0]
        rows[inst] = {
            "ms": b["real_time"] if b.get("time_unit") == "ms" else b["real_time"] / 1e6,
            "costs": [float(c) for c in costs_text.split(",") if c] if costs_text else [],
            "label": label,
            "error": None,
            "nodes": b.get("nodes"),
        }
    return rows


def same_costs(a, b):
    return len(a) == len(b) and all(abs(x - y) <= 1e-6 * max(1.0, abs(x)) for x, y in zip(a, b))


def fmt_ms(row):
    if row is None:
        return "-"
    if row["error"]:
        return row["error"].replace(">", "&gt;")
    ms = row["ms"]
    return f"{ms:.3f}" if ms < 1 else (f"{ms:.1f}" if ms < 1000 else f"{ms:,.0f}")


def repeated_lines(report):
    """Rows of the repeated-queries table: per graph, each query type against the k = 1 query."""
    rows = {}
    for b in report["benchmarks"]:
        if b.get("error_occurred"):
            continue
        kind, graph = b["run_name"].split("/")[:2] if "run_name" in b else b["name"].split("/")[:2]
        rows.setdefault(graph, {})[kind] = (b["median_us"], b["p95_us"])
    lines = []
    for graph, kinds in rows.items():
        base = kinds.get("ksp_exact_k1")
        plain = kinds.get("plain_csr_dijkstra")
        for kind, (med, p95) in kinds.items():
            ref = plain if kind == "dijkstra" else base
            note = " (vs plain)" if kind == "dijkstra" else ""
            ratio = (f"{med / ref[0]:.2f}{note}", f"{p95 / ref[1]:.2f}{note}") if ref and kind not in (
                "plain_csr_dijkstra", "ksp_exact_k1") else ("", "")
            lines.append(f"| {graph} | {kind} | {med:,.1f} | {p95:,.1f} | {ratio[0]} | {ratio[1]} |")
    return lines


def machine():
    model = "unknown CPU"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    mem = ""
    try:
        with open("/proc/meminfo") as f:
            kb = int(f.readline().split()[1])
            mem = f", {kb / 2**20:.0f} GiB"
    except (OSError, ValueError, IndexError):
        pass
    return f"{os.cpu_count()} cores, {model}{mem}, {platform.system()} {platform.release()}"


def commit():
    try:
        sha = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"], capture_output=True,
                             text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", ROOT, "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, check=True).stdout.strip()
        return sha + (" (with uncommitted changes)" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def chart(exact, yen, igraph, cap, path):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("run_ksp_comparison: matplotlib missing (apt-get install python3-matplotlib); no chart")
        return False
    sizes = {f"grid_{s}": s * s for s in (50, 100, 150, 200, 250, 300)}
    sizes.update({"dimacs_NY": 264346, "dimacs_COL": 435666, "dimacs_FLA": 1070376, "dimacs_NW": 1207945})
    fig, ax = plt.subplots(figsize=(8, 5))
    for rows, label, marker in ((exact, "dynroute exact", "o"), (yen, "textbook Yen (ours)", "s"),
                                (igraph, "igraph 0.10 Yen", "^")):
        for group, style in (("grid_", "-"), ("dimacs_", "--")):
            xs, ys, capped_x = [], [], []
            for inst, n in sizes.items():
                if not inst.startswith(group) or inst not in rows:
                    continue
                r = rows[inst]
                if r["error"] and "cap" in r["error"]:
                    capped_x.append(n)
                elif r["ms"] is not None:
                    xs.append(n)
                    ys.append(r["ms"])
            line = ax.plot(xs, ys, style, marker=marker,
                           label=f"{label} ({'grids' if group == 'grid_' else 'DIMACS'})")
            if capped_x:
                ax.plot(capped_x, [cap * 1000] * len(capped_x), linestyle="none", marker="x",
                        color=line[0].get_color())
    ax.axhline(cap * 1000, color="grey", linewidth=0.8, linestyle=":")
    ax.text(sizes["grid_50"], cap * 1000 * 1.15, f"time cap {cap:g} s (x = did not finish)", fontsize=8)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("nodes")
    ax.set_ylabel("time for k = 10 shortest simple paths (ms)")
    ax.set_title("k shortest simple paths, k = 10 (splitmix weights)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    return True


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build", "werror"))
    ap.add_argument("--cap", type=float, default=10.0, help="time cap for the peers, seconds")
    args = ap.parse_args()
    revision = commit()  # before this script writes its own outputs

    exact_r = run_bench(args.build, "ksp_exact", args.cap)
    yen_r = run_bench(args.build, "ksp_yen", args.cap)
    igraph_r = run_bench(args.build, "ksp_igraph", args.cap)
    alt_r = run_bench(args.build, "alternatives", args.cap)
    dij_r = run_bench(args.build, "dijkstra", args.cap, ["--benchmark_filter=/300|NewYork"])
    rep_r = run_bench(args.build, "repeated_queries", args.cap)

    exact = by_instance(exact_r, "exact")
    fresh = by_instance(exact_r, "exact_fresh")
    one = by_instance(exact_r, "dijkstra")
    yen = by_instance(yen_r, "yen")
    igraph = by_instance(igraph_r, "igraph")
    mismatches = []
    lines = []
    for inst, e in exact.items():
        if e["error"]:
            lines.append(f"| {inst} | - | - | {e['error']} | | | | | | |")
            continue
        agree = []
        for name, rows in (("Yen", yen), ("igraph", igraph)):
            r = rows.get(inst)
            if r and not r["error"]:
                ok = same_costs(e["costs"], r["costs"])
                agree.append(f"{name} {'yes' if ok else 'NO'}")
                if not ok:
                    mismatches.append((inst, name, e["costs"], r["costs"]))
        def ratio(r):
            if r is None:
                return "-"
            if r["error"]:
                return "&gt; " + f"{args.cap * 1000 / e['ms']:,.0f}x" if "cap" in r["error"] else "-"
            return f"{r['ms'] / e['ms']:,.0f}x"
        nodes = int(e["nodes"]) if e.get("nodes") else "-"
        k = len(e["costs"])
        d = one.get(inst)
        per_dijkstra = f"{e['ms'] / d['ms']:.2f}x" if d and not d["error"] else "-"
        lines.append(f"| {inst} | {nodes} | {k} | {fmt_ms(e)} | {per_dijkstra} | {fmt_ms(fresh.get(inst))} | {fmt_ms(yen.get(inst))} | "
                     f"{fmt_ms(igraph.get(inst))} | {ratio(yen.get(inst))} / {ratio(igraph.get(inst))} | "
                     f"{', '.join(agree) if agree else 'no peer finished'} |")

    alt_lines = []
    for fam in ("esx", "penalty", "exact_filter"):
        for inst, r in by_instance(alt_r, fam).items():
            alt_lines.append(f"| {inst} | {fam} | {fmt_ms(r)} | {r.get('label', r['error'] or '')} |")

    dij_lines = []
    for b in dij_r["benchmarks"]:
        if b.get("error_occurred"):
            continue
        dij_lines.append(f"| {b['name']} | {b['real_time']:.2f} |")

    rep_lines = repeated_lines(rep_r)

    png = os.path.join(HERE, "ksp_time_vs_size.png")
    have_chart = chart(exact, yen, igraph, args.cap, png)
    now = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    cmd = f"python3 bench/run_ksp_comparison.py --cap {args.cap:g}"
    md = [
        "# k shortest simple paths: dynroute against peers",
        "",
        f"Produced by `{cmd}` on {now}; commit {revision}; machine: {machine()}.",
        "All numbers come from one run of the script; do not edit by hand.",
        "",
        "Instances (bench/support/ksp_instances.hpp): splitmix-weighted grids corner to corner,",
        "DIMACS road topologies with splitmix weights (NY 1 -> 84336, others 1 -> n/3), SUMO turn",
        "graphs with free-flow travel times (Ingolstadt21: the paper's request OD; Bad Hersfeld:",
        "its first car edge to the farthest). k = 10 unless the name says otherwise.",
        "dynroute: median of 5 runs; \"exact\" reuses one KShortestPathsQuery (arrays allocated once,",
        "the search itself timed), \"fresh\" calls k_shortest_paths(), which makes a query object per",
        "call (page faults included); \"one Dijkstra\" is a reused s-t Dijkstra on the same instance",
        f"in the same binary. Peers: one run, capped at {args.cap:g} s; ratios are to \"exact\".",
        "",
        "| instance | nodes | k | dynroute exact (ms) | exact / one Dijkstra | dynroute fresh (ms) | textbook Yen, ours (ms) | igraph 0.10 Yen (ms) | peer time / ours (Yen / igraph) | same cost list |",
        "|---|---|---|---|---|---|---|---|---|---|",
        *lines,
        "",
    ]
    if have_chart:
        md += ["![time against graph size](ksp_time_vs_size.png)", ""]
    md += [
        "## Alternatives with limited overlap (theta = 0.5, k = 3)",
        "",
        "| instance | method | time (ms) | costs, largest pairwise similarity |",
        "|---|---|---|---|",
        *alt_lines,
        "",
        "## Repeated queries on one loaded graph (bench_repeated_queries)",
        "",
        "The same 1,000 random reachable pairs (seed 7, `random_reachable_pairs`, as",
        "`dynroute-ksp --repeat 1000 --random-pairs 7`) for every query type; query objects reused.",
        "Per-query median and p95 over 5 passes (1 on the grid); ratios to dynroute's k = 1 query",
        "(one forward Dijkstra) and, for the Dijkstra query object, to the plain CSR Dijkstra.",
        "",
        "| graph | query | median (us) | p95 (us) | median / k = 1 | p95 / k = 1 |",
        "|---|---|---|---|---|---|",
        *rep_lines,
        "",
        "## Single shortest path (bench_dijkstra, ms)",
        "",
        "| benchmark | time (ms) |",
        "|---|---|",
        *dij_lines,
        "",
    ]
    if mismatches:
        md += ["## COST MISMATCHES", ""] + [f"- {i} vs {n}: ours {a}, theirs {b}" for i, n, a, b in mismatches]
    with open(os.path.join(HERE, "RESULTS.md"), "w") as f:
        f.write("\n".join(md))
    print(f"wrote {os.path.join(HERE, 'RESULTS.md')}" + (f" and {png}" if have_chart else ""))
    if mismatches:
        for m in mismatches:
            print("COST MISMATCH:", m, file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
