"""The decision layer from Python: the library's policies against brute force on random contexts
(fixed seeds), a Python callable as a policy (validated, falling back with each cause counted),
and a Python policy driving a whole SUMO run."""

import json
import os
import random
import subprocess
import sys

import numpy as np
import pytest

import dynroute


def random_context(rng):
    # (vehicle "v", from E0 to E7 at time 0: the callable test checks them)
    edges = ["E%d" % i for i in range(8)]
    candidates = []
    for _ in range(rng.randint(1, 5)):
        middle = rng.sample(edges[1:-1], rng.randint(1, 3))
        candidates.append(dynroute.Candidate(
            ["E0", *middle, "E7"], expected_time=float(rng.choice([50, 60, 60, 75, 90])),
            traffic_lights=rng.randint(0, 3), static_cost=float(rng.randint(30, 80))))
    avoid = rng.sample(edges[1:-1], rng.randint(0, 2))
    mandatory = rng.sample(edges[1:-1], rng.randint(0, 1))
    return dynroute.DecisionContext("v", "E0", "E7", candidates, mandatory=mandatory, avoid=avoid)


def brute_argmin(ctx):
    return min(range(len(ctx.candidates)),
               key=lambda i: (ctx.candidates[i].expected_time, ctx.candidates[i].traffic_lights, i))


def brute_admissible(ctx):
    cs = ctx.candidates
    clean = [i for i, c in enumerate(cs) if not c.forbidden_hit] or list(range(len(cs)))
    most = max(len(cs[i].mandatory_covered) for i in clean)
    return [i for i in clean if len(cs[i].mandatory_covered) == most]


def brute_rules(ctx):
    cs = ctx.candidates
    return min(brute_admissible(ctx),
               key=lambda i: (cs[i].expected_time, cs[i].traffic_lights, i))


@pytest.mark.parametrize("seed", range(60))
def test_library_policies_match_brute_force(seed):
    ctx = random_context(random.Random(seed))
    assert dynroute.ArgminPolicy().decide(ctx).chosen == brute_argmin(ctx)
    assert dynroute.RuleBasedPolicy().decide(ctx).chosen == brute_rules(ctx)
    bayes = dynroute.BayesianPolicy().decide(ctx)
    assert bayes.chosen in brute_admissible(ctx)
    assert bayes.posterior.sum() == pytest.approx(1.0)
    assert bayes.posterior.argmax() == bayes.chosen
    outside = set(range(len(ctx.candidates))) - set(brute_admissible(ctx))
    assert all(bayes.posterior[i] == 0 for i in outside)
    for c in ctx.candidates:
        assert c.forbidden_hit == [e for e in c.edges if e in ctx.preferences.avoid]
        assert c.mandatory_covered == [e for e in c.edges if e in ctx.preferences.mandatory]


@pytest.mark.parametrize("seed", range(30))
def test_a_callable_sees_the_bayesian_view_and_decides(seed):
    ctx = random_context(random.Random(100 + seed))
    seen = []

    def last_admissible(decision):
        seen.append(decision)
        return decision.admissible[-1], "the last one"

    policy = dynroute.CallablePolicy(last_admissible, "last")
    d = policy.decide(ctx)
    bayes = dynroute.BayesianPolicy().decide(ctx)
    (given,) = seen
    assert (given.vehicle, given.current_edge, given.target_edge, given.time) == \
        ("v", "E0", "E7", 0.0)
    assert given.admissible == brute_admissible(ctx)
    assert given.bayes_choice == bayes.chosen
    assert list(given.posterior) == pytest.approx(list(bayes.posterior))
    assert [c.edges for c in given.candidates] == [c.edges for c in ctx.candidates]
    assert {r.criterion for r in given.rankings} >= {"expected time", "posterior"}
    assert d.chosen == brute_admissible(ctx)[-1]
    assert (d.policy, d.reason, d.fallbacks) == ("python:last", "the last one", [])
    assert "The policy's reason: the last one" in d.text
    assert policy.stats["by_policy"] == 1
    assert policy.stats["agree_with_bayes"] == int(d.chosen == bayes.chosen)


def boom(_):
    raise ValueError("no idea")


@pytest.mark.parametrize("answer,cause", [
    (boom, "raised"),
    (lambda d: "path1", "bad_return"),
    (lambda d: None, "bad_return"),
    (lambda d: True, "bad_return"),
    (lambda d: {"reason": "no choice"}, "bad_return"),
    (lambda d: 7, "out_of_range"),
    (lambda d: -1, "out_of_range"),
    (lambda d: 2**70, "out_of_range"),
    (lambda d: np.int64(5), "out_of_range"),
    (lambda d: {"choice": 0, "reason": "forbidden but quick"}, "illegal"),
])
def test_every_bad_answer_falls_back_to_the_rules_and_is_counted(answer, cause):
    ctx = dynroute.DecisionContext("v", "E0", "E9", [
        dynroute.Candidate(["E0", "E5", "E9"], 60.0), dynroute.Candidate(["E0", "E7", "E9"], 75.0)],
        avoid=["E5"])
    policy = dynroute.CallablePolicy(answer, "bad")
    d = policy.decide(ctx)
    assert (d.chosen, d.policy) == (1, "rules")
    assert d.fallbacks[0].startswith(f"python: {cause}: ")
    assert policy.stats["fallbacks"][cause] == 1
    assert sum(policy.stats["fallbacks"].values()) == 1 and policy.stats["by_policy"] == 0


def test_numpy_integers_are_choices():
    ctx = dynroute.DecisionContext("v", "E0", "E9", [
        dynroute.Candidate(["E0", "E5", "E9"], 60.0), dynroute.Candidate(["E0", "E7", "E9"], 75.0)])
    pick = lambda d: np.argmax([c.expected_time for c in d.candidates])  # noqa: E731
    d = dynroute.CallablePolicy(pick, "slowest").decide(ctx)
    assert (d.chosen, d.policy, d.fallbacks) == (1, "python:slowest", [])


def test_keyboard_interrupt_passes_through_a_policy():
    def interrupted(_):
        raise KeyboardInterrupt

    ctx = dynroute.DecisionContext("v", "E0", "E9", [dynroute.Candidate(["E0", "E9"], 30.0)])
    with pytest.raises(KeyboardInterrupt):
        dynroute.CallablePolicy(interrupted, "x").decide(ctx)


def test_no_candidates_is_an_invalid_argument():
    ctx = dynroute.DecisionContext("v", "E0", "E9", [])
    for policy in (dynroute.ArgminPolicy(), dynroute.RuleBasedPolicy(), dynroute.BayesianPolicy(),
                   dynroute.CallablePolicy(lambda d: 0, "x")):
        with pytest.raises(dynroute.InvalidArgument):
            policy.decide(ctx)


# A whole run in a libsumo loop, in its own process (one SUMO per process): a script's head makes
# `nav`, then this loop.
LOOP = """
libsumo.start(["sumo"] + nav.sumo_args())
while not nav.finished:
    libsumo.simulationStep()
    nav.step()
libsumo.close()
nav.close()
"""


def run_script(head, *args):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in sys.path if p))
    done = subprocess.run([sys.executable, "-c", head + LOOP, *map(str, args)],
                          capture_output=True, text=True, env=env, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]


RUN = """
import sys, libsumo, dynroute
kind = sys.argv[2]
def quickest(decision):
    if kind == "raises" and decision.time > 120:
        raise RuntimeError("my model is not loaded")
    i = min(decision.admissible, key=lambda i: decision.candidates[i].expected_time)
    return {"choice": i, "reason": "quickest"} if kind != "out-of-range" else 99
nav = dynroute.sumo.Navigator(libsumo, sys.argv[1], policy=quickest, out=sys.argv[3])
"""


@pytest.mark.parametrize("kind", ["quickest", "raises", "out-of-range"])
def test_a_python_policy_drives_a_whole_run(scenario, tmp_path, kind):
    run_script(RUN, scenario, kind, tmp_path)
    m = json.loads((tmp_path / "metrics.json").read_text())
    stats = m["python_policy"]
    assert m["complete"] and m["policy"] == "python:quickest"
    assert stats["decisions"] == m["decisions"]["count"] > 20
    decisions = [json.loads(line) for line in (tmp_path / "decisions.jsonl").open()]
    assert len(decisions) == stats["decisions"]
    if kind == "quickest":
        assert stats["by_policy"] == stats["decisions"] and stats["fallback_total"] == 0
        assert all(d["policy"] == "python:quickest" for d in decisions)
        assert all(d["model_reason"] == "quickest" for d in decisions)
        # The navigator took the callable's answer: the quickest candidate (each decision's
        # candidates here are all admissible: no preferences), as decisions.jsonl lists them.
        for d in decisions:
            times = [c["expected_time"] for c in d["candidates"]]
            assert d["chosen"] == times.index(min(times))
    elif kind == "raises":
        late = [d for d in decisions if d["time"] > 120]
        assert late and stats["fallbacks"]["raised"] == len(late)
        assert all(d["policy"] == "rules" and d["fallbacks"] ==
                   ["python: raised: my model is not loaded"] for d in late)
    else:
        assert stats["fallbacks"]["out_of_range"] == stats["decisions"]


LLM_DOWN = """
import sys, libsumo, dynroute
nav = dynroute.sumo.Navigator(libsumo, sys.argv[1], policy="llm", out=sys.argv[2],
                              llm_url="http://127.0.0.1:9/v1", llm_timeout=1)
"""


def test_the_llm_policy_without_its_server_falls_back_and_counts_why(scenario, tmp_path):
    run_script(LLM_DOWN, scenario, tmp_path)
    m = json.loads((tmp_path / "metrics.json").read_text())
    llm = m["llm"]
    assert m["complete"] and m["policy"] == "llm" and llm["url"] == "http://127.0.0.1:9/v1"
    assert llm["decisions"] == m["decisions"]["count"] > 20
    assert llm["by_model"] == 0 and llm["fallback_total"] == llm["decisions"]
    assert sum(llm["fallbacks"].values()) == llm["decisions"] and llm["fallbacks"]["unreachable"] > 0
    decisions = [json.loads(line) for line in (tmp_path / "decisions.jsonl").open()]
    assert all(d["policy"] == "rules" and d["fallbacks"][0].startswith("llm: ") for d in decisions)
