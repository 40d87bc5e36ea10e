"""The dynroute navigator inside your own TraCI loop.

dynroute.sumo.Navigator runs what `dynroute-sumo` runs: the same options, the same choice of
controlled vehicles, the same adapter and decisions, the same decisions.jsonl and metrics.json.
The loop is yours, and it goes through the module you pass, `traci` or `libsumo`:

>>> import traci                                                   # doctest: +SKIP
>>> nav = dynroute.sumo.Navigator(traci, "grid4x4.sumocfg", policy="bayes",
...                               penetration=0.3, seed=1, out="runs/bayes")  # doctest: +SKIP
>>> traci.start(["sumo"] + nav.sumo_args())                        # doctest: +SKIP
>>> while not nav.finished:                                        # doctest: +SKIP
...     traci.simulationStep()
...     nav.step()
>>> traci.close()                                                  # doctest: +SKIP
>>> metrics = nav.close()                                          # doctest: +SKIP
"""

import json
import os

from . import _dynroute

__all__ = ["Navigator"]


def _flag(name):
    return "--" + name.replace("_", "-")


def _arguments(scenario, options):
    """dynroute-sumo's argument list for a scenario and keyword options."""
    args = []
    if scenario == "manhattan":
        args += ["--scenario", "manhattan"]
    else:
        args += ["--sumocfg", os.fspath(scenario)]
    for name, value in options.items():
        if value is None or value is False:
            continue
        if value is True:
            args.append(_flag(name))
        elif name == "sumo_args":
            for arg in value:
                args.append(_flag("sumo_arg") + "=" + str(arg))
        else:
            args += [_flag(name), str(value)]
    return args


class Navigator:
    """The dynroute navigator for the vehicles of a SUMO run that your TraCI loop drives.

    Navigator(module, scenario, *, policy="bayes", penetration=0.3, seed=1,
    out="dynroute-sumo-out", **options)

    `module` is `traci` or libsumo's Python module: every SUMO query goes through it, so the
    navigator shares your connection (Debian's Python libsumo embeds its own SUMO: use that
    module, not a second one). `scenario` is a .sumocfg file or "manhattan" (the built-in
    scenario). `policy` is "bayes", "rules", "argmin", "llm" (a language model server: the
    llm_url, llm_model, llm_timeout options), or "static" and "sumo-rerouting" for SUMO's own
    routes and device, or a callable: your own policy. It is called at each decision
    with a dynroute.PolicyInput (the candidates and their features, the Bayesian posterior, the
    rankings, the admissible candidates) and returns an index, (index, reason) or
    {"choice": index, "reason": text}. A policy that raises or returns an index out of range or
    outside the admissible ones falls back to the rule-based policy; metrics.json's
    "python_policy" counts each cause. Every other option of `dynroute-sumo` is a keyword with
    underscores for dashes (signal_lookahead=60, coordination="on", sumo_args=["--time-to-teleport",
    "300"]); bad values raise dynroute.InvalidArgument with dynroute-sumo's message.

    The lifecycle is explicit: start SUMO with `["sumo"] + nav.sumo_args()`; after each
    simulationStep() call nav.step(); stop when nav.finished; close SUMO, then nav.close(), which
    writes metrics.json (and prints dynroute-sumo's table) and returns it as a dict.
    decisions.jsonl is written as the decisions are made, outcomes.jsonl as they resolve.

    Each decision's outcome is what became of it: nav.step() returns those resolved in the step,
    as dicts with outcomes.jsonl's keys. "decision" is the decision's line in decisions.jsonl (from
    0), "status" is "reached" (the vehicle left the decision's target edge), "superseded" (a newer
    decision for the vehicle came first), "arrived" (without passing the target), "vanished"
    (a teleport began, or TraCI removed it) or "unfinished" (the run ended first: written at close()).
    "realised_s" is the time from the decision until then, a learning policy's reward; for
    "reached", "travel_s" (from leaving the decision edge) is what the chosen candidate's
    "expected_s" predicted. Your own subscriptions and other TraCI
    clients are left alone: the navigator subscribes to nothing.

    >>> dynroute.sumo.Navigator(object(), "manhattan", out="/tmp/x")
    Traceback (most recent call last):
    dynroute.InvalidArgument: the TraCI module has no simulation: pass the traci module or libsumo's Python module
    """

    def __init__(self, module, scenario, *, policy="bayes", penetration=0.3, seed=1,
                 out="dynroute-sumo-out", **options):
        python_policy = None if isinstance(policy, str) else policy
        named = policy if python_policy is None else "bayes"  # (parsed, then replaced)
        self._args = _arguments(scenario, dict(policy=named, penetration=penetration, seed=seed,
                                                out=os.fspath(out), **options))
        # SUMO validates its XML inputs against the schemas under SUMO_HOME; Debian's sumo package
        # puts them in /usr/share/sumo but sets the variable for login shells only.
        if "SUMO_HOME" not in os.environ and os.path.isdir("/usr/share/sumo"):
            os.environ["SUMO_HOME"] = "/usr/share/sumo"
        name = getattr(module, "__name__", type(module).__name__)
        policy_name = getattr(python_policy, "__name__", type(python_policy).__name__)
        self._run = _dynroute.SumoRun(module, self._args, name, python_policy, policy_name)
        self._metrics = None

    @property
    def args(self):
        """The equivalent dynroute-sumo arguments (run `dynroute-sumo` with them for the same run)."""
        return list(self._args)

    @property
    def out(self):
        """The output folder: decisions.jsonl, outcomes.jsonl, tripinfo.xml, metrics.json."""
        return self._run.out

    def sumo_args(self):
        """SUMO's options for this run: the scenario, the outputs the report reads, the seed and
        the time window. Start SUMO with ["sumo"] + nav.sumo_args() (or "sumo-gui")."""
        return self._run.sumo_args()

    @property
    def finished(self):
        """True once SUMO expects no more vehicles, the run's end time is reached, or it failed."""
        return self._run.finished

    def step(self):
        """The navigator's step: call it after each simulationStep(). Returns the decisions'
        outcomes resolved in this step (a list of dicts, usually empty)."""
        return self._run.step()

    def close(self):
        """After you closed SUMO: reads its outputs, writes metrics.json and returns it."""
        self._run.close()
        with open(os.path.join(self.out, "metrics.json")) as f:
            self._metrics = json.load(f)
        return self._metrics

    @property
    def failure(self):
        """Why the run stopped early ("SUMO: ..." or "dynroute: ..."), or "" (after close)."""
        return self._run.failure
