#!/usr/bin/env python3
"""Regenerate the measured block of docs/prediction.md: records edgeData (30 s) from Grid 4x4,
Cologne3 and Ingolstadt21 with SUMO, runs dynroute-predict --calibration --json on each, and
writes the tables between the <!-- results:begin --> and <!-- results:end --> markers.

    examples/predict/report.py [--predict build/werror/examples/dynroute-predict]
                               [--shared ../shared] [--doc docs/prediction.md]
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
NETS = [("Grid 4x4", "grid4x4"), ("Cologne3", "cologne3"), ("Ingolstadt21", "ingolstadt21")]
PREDICTORS = ["markov", "last", "ewma", "history", "free_flow"]


def run_net(predict, shared, folder, tmp):
    base = os.path.join(shared, "data", "resco", folder, folder)
    edgedata = os.path.join(tmp, folder + ".edgedata.xml")
    subprocess.run([sys.executable, os.path.join(HERE, "record_edgedata.py"), "--sumocfg",
                    base + ".sumocfg", "--out", edgedata, "--period", "30"], check=True,
                   stdout=subprocess.DEVNULL)
    out = subprocess.run([predict, "--net", base + ".net.xml", "--edgedata", edgedata,
                          "--calibration", "--json"], check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


def horizon_table(name, result):
    lines = [f"**{name}** ({result['intervals']} intervals of {result['period']:g} s). "
             "MAE / median / p90 absolute error in s; coverage of the 80 % interval:", "",
             "| h | pairs | " + " | ".join(PREDICTORS) + " | coverage80 |",
             "|---|---|" + "---|" * len(PREDICTORS) + "---|"]
    for h, row in sorted(result["horizons"].items(), key=lambda kv: int(kv[0])):
        best_mae = min(row[p]["mae"] for p in PREDICTORS[1:])
        best_median = min(row[p]["median_ae"] for p in PREDICTORS[1:])
        cells = []
        for p in PREDICTORS:
            s = row[p]
            cell = f"{s['mae']:.2f} / {s['median_ae']:.2f} / {s['p90_ae']:.2f}"
            if p == "markov" and s["mae"] <= best_mae and s["median_ae"] <= best_median:
                cell = f"**{cell}**"
            cells.append(cell)
        lines.append(f"| {h} | {row['pairs']} | " + " | ".join(cells) +
                     f" | {row['markov']['coverage80']:.3f} |")
    return lines


def calibration_table(name, cal):
    b = cal["brier"]
    lines = [f"**{name}**: {cal['decisions']} decisions; Brier score posterior "
             f"**{b['posterior']:.4f}**, uniform {b['uniform']:.4f}, 0/1 argmin {b['argmin']:.4f}.",
             "", "| chosen posterior | decisions | mean posterior | share really fastest |",
             "|---|---|---|---|"]
    for bin_ in cal["reliability"]:
        lines.append(f"| [{bin_['low']:.1f}, {bin_['high']:.1f}) | {bin_['decisions']} | "
                     f"{bin_['mean_posterior']:.3f} | {bin_['share_fastest']:.3f} |")
    return lines


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--predict", default=os.path.join(ROOT, "build", "werror", "examples",
                                                          "dynroute-predict"))
    parser.add_argument("--shared", default=os.path.join(os.path.dirname(ROOT), "shared"))
    parser.add_argument("--doc", default=os.path.join(ROOT, "docs", "prediction.md"))
    args = parser.parse_args()
    commit = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"],
                            capture_output=True, text=True, check=True).stdout.strip()
    block = [f"Measured at commit {commit} with `examples/predict/report.py` (SUMO 1.15, "
             "seeded demand of the shared scenarios, one hour each).", "",
             "### Forecasts", ""]
    calibration = []
    with tempfile.TemporaryDirectory(prefix="dynroute-report-") as tmp:
        for name, folder in NETS:
            print(f"report: {name} ...", file=sys.stderr)
            result = run_net(args.predict, args.shared, folder, tmp)
            block += horizon_table(name, result) + [""]
            calibration += calibration_table(name, result["calibration"]) + [""]
    block += ["### Posterior calibration", ""] + calibration
    with open(args.doc, encoding="utf-8") as f:
        text = f.read()
    begin, end = "<!-- results:begin -->", "<!-- results:end -->"
    if begin not in text or end not in text:
        sys.exit(f"report: {args.doc} lacks the {begin} / {end} markers")
    head, rest = text.split(begin, 1)
    _, tail = rest.split(end, 1)
    with open(args.doc, "w", encoding="utf-8") as f:
        f.write(head + begin + "\n" + "\n".join(block) + end + tail)
    print(f"report: wrote {args.doc}", file=sys.stderr)


if __name__ == "__main__":
    main()
