"""dynroute: dynamic route planning on road networks, from Python.

Graphs and SUMO nets, shortest paths, exact k shortest paths and alternatives that differ, as
reusable query objects over dynroute's C++ core; the real-time turn travel times (TravelTimes) and
the Markov travel-time predictor; the decision layer's policies and contexts, and your own policy
(CallablePolicy); dynroute.sumo.Navigator, the navigator in your own TraCI loop. docs/python.md is
the guide; help(dynroute.X) documents each name.

>>> import dynroute
>>> net = dynroute.read_sumo_net("grid.net.xml")          # doctest: +SKIP
>>> [p.edges for p in dynroute.KShortestPaths(net).paths("A0B0", "C2C3", k=3)]  # doctest: +SKIP
"""

from ._dynroute import (
    AlternativeSet,
    Alternatives,
    ArgminPolicy,
    BayesianPolicy,
    CallablePolicy,
    Candidate,
    CriterionRanking,
    Decision,
    DecisionContext,
    EdgeForecast,
    Error,
    Graph,
    InvalidArgument,
    Junction,
    KShortestPaths,
    MarkovPredictor,
    ParseError,
    Path,
    PolicyInput,
    Preferences,
    RuleBasedPolicy,
    ShortestPaths,
    SumoNet,
    SumoRun,
    TravelTimes,
    UnknownId,
    __version__,
    expected_red_wait,
    grid,
    random_reachable_pairs,
    read_dimacs,
    read_pace,
    read_sumo_net,
)

__all__ = [
    "AlternativeSet",
    "Alternatives",
    "ArgminPolicy",
    "BayesianPolicy",
    "CallablePolicy",
    "Candidate",
    "CriterionRanking",
    "Decision",
    "DecisionContext",
    "EdgeForecast",
    "Error",
    "Graph",
    "InvalidArgument",
    "Junction",
    "KShortestPaths",
    "MarkovPredictor",
    "ParseError",
    "Path",
    "PolicyInput",
    "Preferences",
    "RuleBasedPolicy",
    "ShortestPaths",
    "SumoNet",
    "SumoRun",
    "TravelTimes",
    "UnknownId",
    "__version__",
    "expected_red_wait",
    "grid",
    "random_reachable_pairs",
    "read_dimacs",
    "read_pace",
    "read_sumo_net",
]

from . import sumo  # noqa: E402 (the navigator in a TraCI loop; needs SumoRun above)
