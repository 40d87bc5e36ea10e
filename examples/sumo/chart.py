#!/usr/bin/env python3
"""Bar chart of dynroute-sumo runs: mean time loss and travel time of the controlled, uncontrolled
and all vehicles, one bar per run.  chart.py --out chart.png DIR [DIR ...]"""
import argparse
import json
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def mode(metrics):
    name = metrics.get("policy", "?")
    return name + ("+coord" if metrics.get("coordination") == "on" else "")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True)
    parser.add_argument("dirs", nargs="+")
    args = parser.parse_args()
    runs = []
    for d in args.dirs:
        with open(os.path.join(d, "metrics.json")) as f:
            runs.append(json.load(f))
    groups = ["controlled", "uncontrolled", "all"]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    width = 0.8 / len(runs)
    for ax, metric, label in zip(axes, ["time_loss", "travel_time"],
                                 ["mean time loss (s)", "mean travel time (s)"]):
        highest = 0.0
        for i, m in enumerate(runs):
            xs = [g + (i - (len(runs) - 1) / 2) * width for g in range(len(groups))]
            values = [m["groups"][g][metric] for g in groups]
            highest = max([highest] + values)
            ax.bar(xs, values, width, label=mode(m))
            for x, v in zip(xs, values):
                ax.text(x, v, f"{v:.0f}", ha="center", va="bottom", fontsize=7)
        ax.set_ylim(0, highest * 1.12 if highest > 0 else 1)  # room for the bars' labels
        ax.set_xticks(range(len(groups)))
        ax.set_xticklabels(groups)
        ax.set_ylabel(label)
        ax.grid(axis="y", alpha=0.3)
    # One legend below both plots, where it covers no bar and no label.
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=len(runs), fontsize=8, frameon=False)
    first = runs[0]
    fig.suptitle(f"dynroute-sumo: penetration {first.get('penetration')}, seed {first.get('seed')}")
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    fig.savefig(args.out, dpi=120)


if __name__ == "__main__":
    main()
