#!/usr/bin/env python3
"""Your own TraCI loop with the dynroute navigator routing a share of the vehicles.

    python3 examples/python/traci_loop.py SCENARIO.sumocfg [--module libsumo|traci]
        [--policy bayes] [--penetration 0.3] [--seed 1] [--out DIR] [--end S]

It is the loop of `dynroute-sumo --sumocfg SCENARIO ...` written in Python: the same options give
the same decisions.jsonl and metrics.json. Between simulationStep() and nav.step() is where your
own code goes (read what you like; your subscriptions are left alone). nav.step() returns what
became of the decisions that resolved in the step: a learning policy's rewards.
"""

import argparse
import importlib

import dynroute


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario", help='a .sumocfg file, or "manhattan"')
    ap.add_argument("--module", choices=["libsumo", "traci"], default="libsumo",
                    help="libsumo (SUMO in this process, fast) or traci (a sumo process, TCP)")
    ap.add_argument("--policy", default="bayes")
    ap.add_argument("--penetration", type=float, default=0.3)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out", default="traci-loop-out")
    ap.add_argument("--end", type=float, help="stop at this simulated time (s)")
    args = ap.parse_args()
    sumo = importlib.import_module(args.module)
    options = {"end": args.end} if args.end else {}
    nav = dynroute.sumo.Navigator(sumo, args.scenario, policy=args.policy,
                                  penetration=args.penetration, seed=args.seed, out=args.out,
                                  **options)
    sumo.start(["sumo"] + nav.sumo_args())
    steps, reached = 0, []
    while not nav.finished:
        sumo.simulationStep()
        for outcome in nav.step():
            if outcome["status"] == "reached":
                reached.append(outcome["realised_s"])
        steps += 1
    sumo.close()
    metrics = nav.close()
    controlled = metrics["groups"]["controlled"]
    print(f"{steps} steps; {metrics['decisions']['count']} decisions; controlled vehicles: "
          f"{controlled['arrived']} arrived, mean time loss {controlled['time_loss']:.1f} s")
    if reached:
        print(f"{len(reached)} decisions reached their targets, {sum(reached) / len(reached):.1f} s "
              "after the decision on average")
    if nav.failure:
        raise SystemExit(f"the run stopped early: {nav.failure}")


if __name__ == "__main__":
    main()
