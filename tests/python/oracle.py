"""Brute force for small graphs: every simple path by depth-first search, shortest distances by
relaxing every arc n times. Independent of dynroute: it reads only the arc lists."""

import math
import pathlib

SCRIPTS = pathlib.Path(__file__).resolve().parent.parent / "scripts"


def random_arcs(rng, n, m, max_weight=9):
    """m random arcs (self-loops and parallel arcs included) with integer weights in [0, max]."""
    tails = [rng.randrange(n) for _ in range(m)]
    heads = [rng.randrange(n) for _ in range(m)]
    weights = [rng.randint(0, max_weight) for _ in range(m)]
    return tails, heads, weights


def simple_paths(n, tails, heads, weights, s, t):
    """Every simple s-t path as (cost, node list, arc list) with arcs as input indices."""
    out_arcs = [[] for _ in range(n)]
    for i, u in enumerate(tails):
        out_arcs[u].append(i)
    found = []

    def walk(v, nodes, arcs, cost):
        if v == t:
            found.append((cost, list(nodes), list(arcs)))
            return
        for a in out_arcs[v]:
            w = heads[a]
            if w in nodes:
                continue
            nodes.append(w)
            arcs.append(a)
            walk(w, nodes, arcs, cost + weights[a])
            nodes.pop()
            arcs.pop()

    walk(s, [s], [], 0)
    return sorted(found, key=lambda p: p[0])


def distances(n, tails, heads, weights, s):
    """Shortest distance from s to every node (Bellman-Ford; weights >= 0)."""
    d = [math.inf] * n
    d[s] = 0
    for _ in range(n):
        for u, v, w in zip(tails, heads, weights):
            if d[u] + w < d[v]:
                d[v] = d[u] + w
    return d
