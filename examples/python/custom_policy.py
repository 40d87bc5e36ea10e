#!/usr/bin/env python3
"""Your own policy deciding for the navigator: here, the fewest traffic lights among the
candidates expected within 10 % of the quickest, with its reason. It is where an RL or PyTorch
agent plugs in: a callable given the decision, returning a candidate's index.

    python3 examples/python/custom_policy.py SCENARIO.sumocfg [--out DIR] [--end S]

It prints how many decisions the policy made, how many fell back to the rules and why, and how
often it agreed with the Bayesian policy.
"""

import argparse

import libsumo

import dynroute


def fewest_lights(decision):
    """Fewest traffic lights within 10 % of the quickest admissible candidate's expected time."""
    quickest = min(decision.candidates[i].expected_time for i in decision.admissible)
    near = [i for i in decision.admissible
            if decision.candidates[i].expected_time <= 1.1 * quickest]
    choice = min(near, key=lambda i: (decision.candidates[i].traffic_lights,
                                      decision.candidates[i].expected_time))
    lights = decision.candidates[choice].traffic_lights
    return choice, f"{lights} traffic lights, within 10 % of the quickest"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario", help='a .sumocfg file, or "manhattan"')
    ap.add_argument("--out", default="custom-policy-out")
    ap.add_argument("--end", type=float, help="stop at this simulated time (s)")
    args = ap.parse_args()
    options = {"end": args.end} if args.end else {}
    nav = dynroute.sumo.Navigator(libsumo, args.scenario, policy=fewest_lights, out=args.out,
                                  **options)
    libsumo.start(["sumo"] + nav.sumo_args())
    while not nav.finished:
        libsumo.simulationStep()
        nav.step()
    libsumo.close()
    stats = nav.close()["python_policy"]
    print(f"{stats['name']}: {stats['by_policy']} of {stats['decisions']} decisions, "
          f"{stats['agree_with_bayes']} as Bayes would; fell back {stats['fallback_total']} "
          f"times {stats['fallbacks']}")


if __name__ == "__main__":
    main()
