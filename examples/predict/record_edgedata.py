#!/usr/bin/env python3
"""Record a SUMO edgeData series (per edge and interval: traveltime, speed, entered, ...) for
dynroute-predict.

    record_edgedata.py --sumocfg CFG --out edgedata.xml [--period 30] [--end SECONDS]

Runs `sumo -c CFG -a <edgeData additional>` once; SUMO_HOME defaults to /usr/share/sumo.
"""
import argparse
import os
import subprocess
import sys
import tempfile


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sumocfg", required=True, help="the SUMO configuration to run")
    parser.add_argument("--out", required=True, help="the edgeData file to write")
    parser.add_argument("--period", type=float, default=30.0, help="interval length, s")
    parser.add_argument("--end", type=float, help="stop SUMO at this time (default: the config's)")
    args = parser.parse_args()
    if not args.period > 0:
        parser.error(f"--period {args.period} must be > 0")
    if not os.path.isfile(args.sumocfg):
        parser.error(f"--sumocfg {args.sumocfg}: no such file")

    env = dict(os.environ)
    env.setdefault("SUMO_HOME", "/usr/share/sumo")
    out = os.path.abspath(args.out)
    with tempfile.TemporaryDirectory(prefix="dynroute-edgedata-") as tmp:
        additional = os.path.join(tmp, "edgedata.add.xml")
        with open(additional, "w", encoding="utf-8") as f:
            f.write(f'<additional><edgeData id="dynroute" period="{args.period}" '
                    f'file="{out}" excludeEmpty="false"/></additional>\n')
        cmd = ["sumo", "-c", args.sumocfg, "-a", additional, "--no-step-log", "true",
               "--no-warnings", "true"]
        if args.end is not None:
            cmd += ["--end", str(args.end)]
        result = subprocess.run(cmd, env=env, capture_output=True, text=True)
    if result.returncode != 0:
        sys.stderr.write(result.stdout + result.stderr)
        sys.stderr.write(f"record_edgedata: sumo exited with {result.returncode}: {' '.join(cmd)}\n")
        return 1
    print(f"record_edgedata: wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
