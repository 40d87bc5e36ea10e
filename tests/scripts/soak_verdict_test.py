#!/usr/bin/env python3
"""examples/sumo/soak.py's verdict on hand-made samples (no SUMO): the memory allowance of 256 B
per decision plus 16 KiB per vehicle more running at the busiest sample than at the first, each
against figures worked out by hand; too few samples, a window without decisions and a latency
that grows each fail, saying so.

    soak_verdict_test.py SOAK_PY
"""
import importlib.util
import sys

MIB = 2**20


def check(condition, message):
    if not condition:
        sys.exit("FAILED: " + message)


def samples(rss, running, decisions=1000, p95=(300, 300, 300, 300)):
    """Four samples of the hour, 15 minutes apart (RSS in MiB)."""
    return [{"time_s": 58500 + 900 * i, "rss_mib": rss[i], "running": running[i],
             "decisions": decisions, "latency_us": {"p95": p95[i]}} for i in range(len(rss))]


def main():
    spec = importlib.util.spec_from_file_location("soak", sys.argv[1])
    soak = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(soak)
    verdict = soak.verdict
    # 3000 decisions after the first sample: 256 B each is 750 KiB. The busiest sample (the
    # third, 400 running) has 100 more than the first: 1600 KiB more. Allowed: 2350 KiB.
    allowed = (3000 * 256 + 100 * 16 * 1024) / MIB
    check(verdict(samples([100, 101, 102, 100 + allowed], [300, 350, 400, 250])) == [],
          "at the allowance: stable")
    over = verdict(samples([100, 101, 102, 100 + allowed + 0.01], [300, 350, 400, 250]))
    check(len(over) == 1 and "grew from 100.0 to 102.3 MiB" in over[0] and
          "259 B per decision beyond 16 KiB for each of the 100 more vehicles" in over[0],
          f"just over the allowance: {over}")
    # The allowance follows the busiest sample, not the last; fewer running than at first: none.
    check(verdict(samples([100, 100, 100, 100 + 1.0], [300, 300, 300, 500])) == [],
          "the last sample is the busiest: 200 vehicles and 3000 decisions, 3.9 MiB allowed")
    fewer = verdict(samples([100, 100, 100, 100 + 1.0], [300, 200, 100, 50]))
    check(len(fewer) == 1 and "350 B per decision beyond 16 KiB for each of the 0 more" in fewer[0],
          f"no vehicle more running: 256 B per decision alone: {fewer}")
    check(verdict(samples([100, 100, 100], [1, 1, 1])) == ["only 3 samples within the hour"],
          "three samples")
    idle = samples([100, 100, 100, 100], [1, 1, 1, 1])
    idle[2]["decisions"] = 0
    check(verdict(idle) == ["a window without decisions"], f"idle window: {verdict(idle)}")
    slow = samples([100] * 4, [1] * 4, p95=(300, 300, 451, 300))
    check(len(verdict(slow)) == 1 and "451 us at 60300 s against 300 us" in verdict(slow)[0],
          f"latency: {verdict(slow)}")
    check(verdict(slow, latency=False) == [], "latency left out with --memory-only")
    print("soak_verdict: ok")


if __name__ == "__main__":
    main()
