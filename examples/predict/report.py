#!/usr/bin/env python3
"""Regenerate the measured block of docs/prediction.md: records edgeData (30 s) with SUMO from Grid
4x4, Cologne3 and Ingolstadt21 (the issue's nets), Hangzhou 4x4, Cologne1 and Ingolstadt1, runs
dynroute-predict --calibration --json on each, and writes the tables between the
<!-- results:begin --> and <!-- results:end --> markers.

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
# (name, sumocfg, net) under ../shared/data; the first three are the issue's, the others more nets.
NETS = [("Grid 4x4", "resco/grid4x4/grid4x4.sumocfg", "resco/grid4x4/grid4x4.net.xml"),
        ("Cologne3", "resco/cologne3/cologne3.sumocfg", "resco/cologne3/cologne3.net.xml"),
        ("Ingolstadt21", "resco/ingolstadt21/ingolstadt21.sumocfg",
         "resco/ingolstadt21/ingolstadt21.net.xml"),
        ("Hangzhou 4x4", "hangzhou4x4/hangzhou_4x4_gudang_18041610_1h.sumocfg",
         "hangzhou4x4/hangzhou_4x4_gudang_18041610_1h.net.xml"),
        ("Cologne1", "resco/cologne1/cologne1.sumocfg", "resco/cologne1/cologne1.net.xml"),
        ("Ingolstadt1", "resco/ingolstadt1/ingolstadt1.sumocfg",
         "resco/ingolstadt1/ingolstadt1.net.xml")]
PREDICTORS = ["markov", "last", "ewma", "history", "free_flow"]


def run_net(predict, shared, sumocfg, net, tmp):
    data = os.path.join(shared, "data")
    edgedata = os.path.join(tmp, os.path.basename(net) + ".edgedata.xml")
    subprocess.run([sys.executable, os.path.join(HERE, "record_edgedata.py"), "--sumocfg",
                    os.path.join(data, sumocfg), "--out", edgedata, "--period", "30"], check=True,
                   stdout=subprocess.DEVNULL)
    out = subprocess.run([predict, "--net", os.path.join(data, net), "--edgedata", edgedata,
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
    if cal["decisions"] == 0:
        return [f"**{name}**: no decision with two or more alternatives could be scored."]
    lines = [f"**{name}**: {cal['decisions']} decisions; Brier score posterior "
             f"**{b['posterior']:.4f}**, uniform {b['uniform']:.4f}, 0/1 argmin {b['argmin']:.4f}; "
             f"calibration error {cal['calibration_error']:.3f}.",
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
             "the shared scenarios' own demand, one hour each). A bold cell: at or below the best "
             "baseline on both MAE and median.", "",
             "### Forecasts", ""]
    calibration = []
    with tempfile.TemporaryDirectory(prefix="dynroute-report-") as tmp:
        for name, sumocfg, net in NETS:
            print(f"report: {name} ...", file=sys.stderr)
            result = run_net(args.predict, args.shared, sumocfg, net, tmp)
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
