#!/usr/bin/env python3
"""The soak run: Ingolstadt21 for its whole hour (57,600 to 61,200 s, then until the last vehicle
arrives) with 30 % of the vehicles under dynroute's bayes policy with coordination, sampling the
driver's memory and its decision latency every 15 simulated minutes (metrics.json,
timing.samples). Fails if the resident set at the end of the hour exceeds the one at 15 minutes by
more than 256 bytes per decision made in between, plus 16 KiB for each vehicle more running at the
busiest sample than at 15 minutes (the simulator's own state, see BYTES_PER_VEHICLE), if a window
has no decisions, or if a window's decision latency p95 exceeds the first window's by more than
50 %.

    soak.py DATA_DIR [--sim BIN] [--out DIR] [--doc docs/results.md] [--memory-only]

--memory-only judges the memory alone (the test suite's use: its tests share the machine, and a
latency measured beside them says more about them than about the navigator).

With --doc it writes its section of docs/results.md (between the soak markers; reproduce.py keeps
that section when it rewrites the page).
"""
import argparse
import json
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
from reproduce import SOAK, commit_text, default_sim, machine, write_section  # noqa: E402

BEGIN, END = SOAK
# Memory may grow by at most this many bytes per decision between the first and the last sample of
# the hour (SUMO's own records of the vehicles grow too; measured: about 130 B a decision).
BYTES_PER_DECISION, LATENCY_GROWTH = 256, 1.50
# The resident set keeps the simulator's high-water mark, and each vehicle on the road holds its
# own state. Measured: two runs of the hour, coordination on and off, grew by 1.47 and 1.26 MiB
# from 15 to 45 minutes with 108 and 93 more vehicles running and the same number of decisions;
# the difference, 0.21 MiB for 15 vehicles, is 14.3 KiB a vehicle (each run's growth alone over
# its vehicles gives about 14 KiB too). Growth up to this many bytes per vehicle of the rise in
# the most vehicles running, over the first sample's, is the simulator's, not a leak.
BYTES_PER_VEHICLE = 16 * 1024


def run(args):
    cfg = os.path.join(args.data_dir, "resco", "ingolstadt21", "ingolstadt21.sumocfg")
    if not os.path.exists(cfg):  # (a user's clone without ../shared)
        if os.environ.get("CI") == "true":
            sys.exit(f"soak: FAILED: CI=true but the shared data is missing: {cfg}")
        print(f"SKIPPED: the soak run needs the shared data sets ({cfg})")
        sys.exit(77)
    command = [args.sim, "--sumocfg", cfg, "--policy", "bayes", "--coordination", "on",
               "--penetration", "0.3", "--seed", "1", "--sample-period", "900", "--out", args.out]
    started = time.monotonic()
    result = subprocess.run(command, capture_output=True, text=True)
    if result.returncode != 0:
        sys.exit(f"soak: {' '.join(command)}: exit {result.returncode}\n{result.stderr}")
    with open(os.path.join(args.out, "metrics.json")) as f:
        return command, json.load(f), time.monotonic() - started


def verdict(samples, latency=True):
    """The failures, if any: memory (and, if asked, latency) growing over the hour."""
    hour = [s for s in samples if s["time_s"] <= 61200 + 1e-6]
    if len(hour) < 4:
        return [f"only {len(hour)} samples within the hour"]
    failures = []
    first, last = hour[0], hour[-1]
    decisions = sum(s["decisions"] for s in hour[1:])
    growth = (last["rss_mib"] - first["rss_mib"]) * 2**20
    more_running = max(0, max(s["running"] for s in hour) - first["running"])
    if any(s["decisions"] == 0 for s in hour):
        failures.append("a window without decisions")
    elif growth > BYTES_PER_DECISION * decisions + BYTES_PER_VEHICLE * more_running:
        failures.append(f"resident set grew from {first['rss_mib']:.1f} to {last['rss_mib']:.1f} MiB, "
                        f"{(growth - BYTES_PER_VEHICLE * more_running) / decisions:.0f} B per "
                        f"decision beyond {BYTES_PER_VEHICLE // 1024} KiB for each of the "
                        f"{more_running} more vehicles running at the busiest sample")
    base = first["latency_us"]["p95"]
    for s in hour[1:] if latency else []:
        if s["decisions"] > 0 and s["latency_us"]["p95"] > LATENCY_GROWTH * base:
            failures.append(f"decision latency p95 {s['latency_us']['p95']:.0f} us at "
                            f"{s['time_s']:.0f} s against {base:.0f} us in the first window")
    return failures


def section(command, metrics, wall, failures):
    rows = ["| simulated time | minutes into the hour | running vehicles | decisions in the window "
            "| latency p50 us | latency p95 us | latency max us | RSS MiB | peak RSS MiB |",
            "|---|---|---|---|---|---|---|---|---|"]
    for s in metrics["timing"]["samples"]:
        lat = s["latency_us"]
        rows.append(f"| {s['time_s']:.0f} s | {(s['time_s'] - 57600) / 60:.0f} | {s['running']} | "
                    f"{s['decisions']} | {lat['p50']:.0f} | {lat['p95']:.0f} | {lat['max']:.0f} | "
                    f"{s['rss_mib']:.1f} | {s['peak_rss_mib']:.1f} |")
    controlled = metrics["groups"]["controlled"]
    verdict_text = ("stable: " if not failures else "NOT stable: ") + (
        "; ".join(failures) if failures else
        f"the resident set grew by at most {BYTES_PER_DECISION} bytes per decision from 15 to 60 "
        f"minutes beyond {BYTES_PER_VEHICLE // 1024} KiB per vehicle more running at the busiest "
        f"sample, and no window's latency p95 is above {LATENCY_GROWTH:.1f} x the first's")
    return [BEGIN, "", "## Soak: Ingolstadt21, the whole hour, controller on", "",
            f"Written by `examples/sumo/soak.py` at commit {commit_text()}, "
            f"{time.strftime('%Y-%m-%d')}, on {machine()}.", "", "```", " ".join(command), "```",
            "", f"{metrics['decisions']['count']} decisions, {controlled['arrived']} of "
            f"{controlled['count']} controlled vehicles arrived, wall time {wall:.1f} s. "
            "Samples every 15 simulated minutes (the driver's own process; decision latency is "
            "each decision's own time, phases a and b, the sink left out):", ""] + rows + [
            "", f"Verdict: {verdict_text}.", "", END]


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("data_dir")
    parser.add_argument("--sim", default=default_sim())
    parser.add_argument("--out", default=os.path.join(ROOT, "build", "soak"))
    parser.add_argument("--doc", help="write the soak section of this page (docs/results.md)")
    parser.add_argument("--memory-only", action="store_true", help="judge the memory alone")
    args = parser.parse_args()
    command, metrics, wall = run(args)
    failures = verdict(metrics["timing"]["samples"], latency=not args.memory_only)
    for s in metrics["timing"]["samples"]:
        print(f"soak: {s['time_s']:.0f} s: RSS {s['rss_mib']:.1f} MiB, latency p95 "
              f"{s['latency_us']['p95']:.0f} us over {s['decisions']} decisions")
    if args.doc:
        write_section(args.doc, BEGIN, END, section(command, metrics, wall, failures), "soak")
    if failures:
        sys.exit("soak: FAILED: " + "; ".join(failures))
    print("soak: stable")


if __name__ == "__main__":
    main()
