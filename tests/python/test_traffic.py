"""MarkovPredictor from Python: the transition matrices and state distributions against the
model's formulas computed here with numpy from the same observations (markov.hpp's contract),
on random observation sequences with fixed seeds; SUMO edge ids on a net; bad input."""

import math
import random

import numpy as np
import pytest

import dynroute

THRESHOLDS = [0.2, 0.7, 1.6]


def state_of(travel_time, free):
    if travel_time < 0:
        return 0  # no vehicle: free flow
    r = math.log(travel_time / free)
    return sum(r >= t for t in THRESHOLDS)


def oracle_matrices(sequences, classes, alpha=0.5, beta=3.0, k=4):
    """P_edge for every edge from the state sequences, by the contract's formulas."""
    n_edge = {v: np.zeros((k, k)) for v in sequences}
    for v, states in sequences.items():
        for a, b in zip(states, states[1:]):
            n_edge[v][a, b] += 1
    n_class = {}
    for v, n in n_edge.items():
        n_class.setdefault(classes[v], np.zeros((k, k)))
        n_class[classes[v]] += n
    out = {}
    for v, n in n_edge.items():
        nc = n_class[classes[v]]
        p_class = np.array([(nc[i] + alpha) / (nc[i].sum() + k * alpha) if nc[i].sum() > 0
                            else np.eye(k)[i] for i in range(k)])
        out[v] = (n + beta * p_class) / (n.sum(axis=1, keepdims=True) + beta)
    return out


@pytest.mark.parametrize("seed", range(25))
def test_matrices_and_distributions_match_the_formulas(seed):
    rng = random.Random(seed)
    n = rng.randint(1, 5)
    free = [rng.uniform(5, 30) for _ in range(n)]
    classes = [rng.randrange(2) for _ in range(n)]
    mp = dynroute.MarkovPredictor(free, classes)
    sequences = {v: [] for v in range(n)}
    for _ in range(rng.randint(2, 40)):
        times = [rng.choice([-1.0, f * rng.choice([1.0, 1.5, 3.0, 8.0])]) for f in free]
        mp.observe_all(np.array(times), entered=np.ones(n))
        for v, t in enumerate(times):
            sequences[v].append(state_of(t, free[v]))
    expected = oracle_matrices(sequences, classes)
    for v in range(n):
        assert mp.state(v) == sequences[v][-1]
        assert mp.transition_matrix(v) == pytest.approx(expected[v], abs=1e-12)
        for h in (0, 1, 3):
            start = np.eye(4)[sequences[v][-1]]
            pi = start @ np.linalg.matrix_power(expected[v], h)
            assert mp.state_distribution(v, h) == pytest.approx(pi, abs=1e-9)


def test_congestion_raises_the_forecast_and_its_interval_holds_the_median():
    mp = dynroute.MarkovPredictor([10.0, 10.0])
    for _ in range(10):
        mp.observe(0, travel_time=45.0, entered=2)  # jammed-ish: 4.5 x free flow
        mp.observe(1, travel_time=10.0, entered=2)
    slow, fast = mp.expected_time(0, 1), mp.expected_time(1, 1)
    assert slow[0] > 2 * fast[0] and fast[0] == pytest.approx(10.0, rel=0.25)
    f = mp.forecast(0, 1)
    assert f.lower <= f.median <= f.upper and f.lower <= f.point <= f.upper
    route = mp.predict_path([0, 1], delays=[0.0, 5.0])
    assert route[0] == pytest.approx(slow[0] + 5.0 + mp.expected_time(1, 2)[0], rel=0.2)


def test_for_net_takes_sumo_edge_ids(grid_net_file):
    net = dynroute.read_sumo_net(str(grid_net_file))
    mp = dynroute.MarkovPredictor.for_net(net)
    assert mp.num_edges == net.num_nodes and mp.num_states == 4
    edge = net.edges[3]
    mp.observe(edge, travel_time=1000.0, entered=1)
    assert mp.state(edge) == mp.state(3) == 3
    with pytest.raises(dynroute.UnknownId, match="unknown edge id 'nowhere'"):
        mp.state("nowhere")


@pytest.mark.parametrize("call,message", [
    (lambda: dynroute.MarkovPredictor([10.0]).state(1), "1 is no edge: expected an int in [0, 1)"),
    (lambda: dynroute.MarkovPredictor([10.0]).state("E0"), "'E0' is no edge"),
    (lambda: dynroute.MarkovPredictor([0.0]), "free-flow"),
    (lambda: dynroute.MarkovPredictor([10.0], thresholds=[0.5, 0.2]), "must be finite and increase"),
    (lambda: dynroute.MarkovPredictor([10.0], alpha=0.0), "alpha must be finite and > 0"),
    (lambda: dynroute.MarkovPredictor([10.0]).observe(0, travel_time=math.nan),
     "travel_time NaN"),
    (lambda: dynroute.MarkovPredictor([10.0]).observe_all([1.0, 2.0]),
     "expected one number per edge (1)"),
    (lambda: dynroute.MarkovPredictor([10.0]).expected_time(0, -1), "h -1 < 0"),
    (lambda: dynroute.MarkovPredictor([10.0]).predict_path([0], delays=[1.0, 2.0]),
     "1 edges but 2 delays"),
    (lambda: dynroute.MarkovPredictor.for_net(dynroute.grid(2, 2)), "expected a SumoNet"),
])
def test_bad_input_is_named(call, message):
    with pytest.raises(dynroute.InvalidArgument) as caught:
        call()
    assert message in str(caught.value)
