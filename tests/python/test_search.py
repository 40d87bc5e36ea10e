"""The query objects from Python against brute force on many small random graphs (fixed seeds),
with metrics given in input order and placed by arc id through Graph.arc_of_input."""

import math
import tracemalloc

import numpy as np
import pytest

import dynroute
from oracle import SCRIPTS, distances, random_arcs, simple_paths


def build(rng, n, m):
    tails, heads, weights = random_arcs(rng, n, m)
    g = dynroute.Graph(n, tails, heads, [float(w) for w in weights])
    return g, tails, heads, weights


def input_arcs(g, path):
    """The path's arcs as input indices (arc_of_input inverted)."""
    input_of = {int(a): i for i, a in enumerate(g.arc_of_input)}
    return [input_of[int(a)] for a in path.arcs]


@pytest.mark.parametrize("seed", range(40))
def test_shortest_paths_match_brute_force(seed):
    import random

    rng = random.Random(seed)
    n = rng.randint(2, 8)
    g, tails, heads, weights = build(rng, n, rng.randint(0, 20))
    sp = dynroute.ShortestPaths(g)
    for s in range(n):
        expected = distances(n, tails, heads, weights, s)
        assert sp.distances(s).tolist() == [float(d) for d in expected]
        for t in range(n):
            p = sp.path(s, t)
            if math.isinf(expected[t]):
                assert p is None
                continue
            assert p.cost == expected[t]
            arcs = input_arcs(g, p)
            assert p.nodes[0] == s and p.nodes[-1] == t
            assert [tails[a] for a in arcs] == p.nodes[:-1].tolist()
            assert [heads[a] for a in arcs] == p.nodes[1:].tolist()
            assert sum(weights[a] for a in arcs) == p.cost


@pytest.mark.parametrize("seed", range(40))
def test_k_shortest_paths_match_brute_force(seed):
    import random

    rng = random.Random(1000 + seed)
    n = rng.randint(2, 7)
    g, tails, heads, weights = build(rng, n, rng.randint(1, 16))
    ksp = dynroute.KShortestPaths(g)
    for s in range(n):
        for t in range(n):
            every = simple_paths(n, tails, heads, weights, s, t)
            k = rng.randint(1, 6)
            got = ksp.paths(s, t, k)
            assert [p.cost for p in got] == [float(c) for c, _, _ in every[:k]]
            seen = set()
            for p in got:
                arcs = tuple(input_arcs(g, p))
                assert arcs in {tuple(a) for _, _, a in every}, "not a simple s-t path"
                assert arcs not in seen, "a path reported twice"
                seen.add(arcs)


def similarity(p, q, length):
    """Shared length over the shorter path's length (1 if both have length 0)."""
    shared = sum(length[a] for a in set(p) & set(q))
    shorter = min(sum(length[a] for a in p), sum(length[a] for a in q))
    return 1.0 if shorter == 0 else shared / shorter


@pytest.mark.parametrize("seed", range(30))
def test_exact_filter_alternatives_match_brute_force(seed):
    import random

    rng = random.Random(2000 + seed)
    n = rng.randint(3, 7)
    tails, heads, _ = random_arcs(rng, n, rng.randint(3, 16))
    # Distinct powers of two: every path has its own cost, so the cost order has no ties and
    # the greedy filter's answer is unique.
    weights = [2**i for i in rng.sample(range(len(tails)), len(tails))]
    g = dynroute.Graph(n, tails, heads, [float(w) for w in weights])
    alt = dynroute.Alternatives(g)
    theta = rng.choice([0.0, 0.3, 0.5, 0.8, 1.0])
    for s in range(n):
        for t in range(n):
            if s == t:
                continue
            every = simple_paths(n, tails, heads, weights, s, t)
            found = alt.paths(s, t, k=3, theta=theta, method="exact_filter", max_stretch=1e9)
            if not every:
                assert len(found) == 0
                continue
            got = [input_arcs(g, p) for p in found.paths]
            # The greedy filter over the cost order: the first path always, then each one
            # dissimilar enough to all kept so far.
            kept = []
            for cost, _, arcs in every:
                if len(kept) == 3:
                    break
                if all(similarity(arcs, q, weights) <= theta + 1e-12 for _, q in kept):
                    kept.append((cost, arcs))
            assert [p.cost for p in found.paths] == [float(c) for c, _ in kept]
            assert got == [arcs for _, arcs in kept]
            for i, p in enumerate(got):
                assert found.stretch[i] == pytest.approx(found.paths[i].cost / found.paths[0].cost
                                                         if found.paths[0].cost else 1.0)
                for j, q in enumerate(got):
                    expected = 1.0 if i == j else similarity(p, q, weights)
                    assert found.similarity[i, j] == pytest.approx(expected)
                    if i != j:
                        assert expected <= theta + 1e-12


@pytest.mark.parametrize("method", ["esx", "penalty"])
def test_heuristic_alternatives_are_simple_dissimilar_and_bounded(method, rng):
    for _ in range(30):
        n = rng.randint(3, 8)
        tails, heads, weights = random_arcs(rng, n, rng.randint(4, 20))
        weights = [w + 1 for w in weights]
        g = dynroute.Graph(n, tails, heads, [float(w) for w in weights])
        s, t = rng.randrange(n), rng.randrange(n)
        every = simple_paths(n, tails, heads, weights, s, t)
        found = dynroute.Alternatives(g).paths(s, t, k=4, theta=0.5, method=method,
                                               max_stretch=2.0)
        if not every:
            assert len(found) == 0
            continue
        assert found.paths[0].cost == every[0][0]
        simple = {tuple(a) for _, _, a in every}
        got = [input_arcs(g, p) for p in found.paths]
        for i, p in enumerate(got):
            assert tuple(p) in simple
            assert found.paths[i].cost <= 2.0 * found.paths[0].cost
            for q in got[:i]:
                assert similarity(p, q, weights) <= 0.5 + 1e-12


def test_integer_metrics_give_integer_costs_and_match_float():
    g = dynroute.grid(12, 12)
    assert g.weights.dtype == np.uint32
    ksp = dynroute.KShortestPaths(g)
    as_int = ksp.paths(0, 143, 5)
    as_float = ksp.paths(0, 143, 5, weights=g.weights.astype(np.float64))
    assert all(isinstance(p.cost, int) for p in as_int)
    assert all(isinstance(p.cost, float) for p in as_float)
    assert [p.cost for p in as_int] == [int(p.cost) for p in as_float]


def test_weights_are_read_in_place_not_copied():
    g = dynroute.Graph(3, [0, 1, 0], [1, 2, 2], [1.0, 1.0, 5.0])
    w = np.array([1.0, 5.0, 1.0])  # by arc id: 0->1, 0->2, 1->2
    sp = dynroute.ShortestPaths(g)
    assert sp.path(0, 2, weights=w).nodes.tolist() == [0, 1, 2]
    w[1] = 0.5  # the same array, changed between queries
    assert sp.path(0, 2, weights=w).nodes.tolist() == [0, 2]
    # Other dtypes and sequences are converted (a copy): the result is the same.
    assert sp.path(0, 2, weights=[1, 0, 1]).cost == 0.0
    assert sp.path(0, 2, weights=np.array([3, 1, 3], dtype=np.int64)).cost == 1.0


def test_a_float64_metric_is_not_copied_and_a_strided_one_is():
    g = dynroute.grid(200, 200)
    sp = dynroute.ShortestPaths(g)
    contiguous = g.weights.astype(np.float64)
    strided = np.repeat(contiguous, 2)[::2]  # the same values, not contiguous: converted
    size = contiguous.nbytes
    peaks = []
    for w in (contiguous, strided):
        tracemalloc.start()
        sp.path(0, g.num_nodes - 1, weights=w)
        peaks.append(tracemalloc.get_traced_memory()[1])
        tracemalloc.stop()
    assert peaks[0] < size // 10 and peaks[1] >= size  # numpy's copy shows in the traced memory


def test_uint32_weights_are_read_in_place_too():
    g = dynroute.Graph(3, [0, 1, 0], [1, 2, 2], [1.0, 1.0, 5.0])
    w = np.array([1, 5, 1], dtype=np.uint32)  # by arc id: 0->1, 0->2, 1->2
    sp = dynroute.ShortestPaths(g)
    first = sp.path(0, 2, weights=w)
    assert (first.nodes.tolist(), first.cost) == ([0, 1, 2], 2)
    w[1] = 1
    assert sp.path(0, 2, weights=w).nodes.tolist() == [0, 2]


def test_strided_weights_are_converted():
    g = dynroute.Graph(3, [0, 1, 0], [1, 2, 2], [1.0, 1.0, 5.0])
    strided = np.array([1.0, -1.0, 9.0, -1.0, 1.0, -1.0])[::2]  # 1, 9, 1: not contiguous
    assert dynroute.ShortestPaths(g).path(0, 2, weights=strided).cost == 2.0


def test_query_objects_are_reusable_across_many_queries(rng):
    g = dynroute.grid(20, 20)
    pairs = dynroute.random_reachable_pairs(g, 30, seed=3)
    sp, ksp = dynroute.ShortestPaths(g), dynroute.KShortestPaths(g)
    for s, t in pairs.tolist():
        best = ksp.paths(s, t, 3)
        assert best[0].cost == sp.path(s, t).cost == sp.distances(s)[t]
        assert [p.cost for p in best] == sorted(p.cost for p in best)


def test_random_reachable_pairs_are_reachable_and_seeded():
    g = dynroute.read_dimacs(str(SCRIPTS / "two_islands.gr"))
    pairs = dynroute.random_reachable_pairs(g, 8, seed=5)
    assert pairs.shape == (8, 2)
    sp = dynroute.ShortestPaths(g)
    assert all(sp.path(int(s), int(t)) is not None for s, t in pairs)
    assert (dynroute.random_reachable_pairs(g, 8, seed=5) == pairs).all()
