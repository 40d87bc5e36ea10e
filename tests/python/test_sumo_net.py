"""SumoNet against SUMO's own Python library: sumolib reads the same file, its Dijkstra
(Net.getShortestPath, on edge lengths) is the oracle for the shortest paths, and its connections
say which turns exist."""

import random

import numpy as np
import pytest
import sumolib

import dynroute


def by_edge_length(net):
    """A metric by arc id: the length of the edge each turn enters (what sumolib's getShortestPath
    sums, minus the first edge)."""
    return net.edge_lengths()[net.heads]


def check_against_sumolib(path, limit_pairs, seed):
    net = dynroute.read_sumo_net(str(path))
    reference = sumolib.net.readNet(str(path), withInternal=False)
    usable = [e for e in net.edges]
    assert set(usable) == {e.getID() for e in reference.getEdges()
                           if e.getFunction() != "internal" and e.allows("passenger")}
    rng = random.Random(seed)
    sp = dynroute.ShortestPaths(net)
    w = by_edge_length(net)
    for _ in range(limit_pairs):
        a, b = rng.sample(usable, 2)
        ours = sp.path(a, b, weights=w)
        edges, cost = reference.getShortestPath(reference.getEdge(a), reference.getEdge(b),
                                                vClass="passenger")
        if edges is None:
            assert ours is None, f"{a} -> {b}: sumolib finds no route"
            continue
        assert ours is not None, f"{a} -> {b}: sumolib finds {[e.getID() for e in edges]}"
        first = reference.getEdge(a).getLength()
        assert ours.cost + first == pytest.approx(cost, rel=1e-9, abs=1e-6)
        for u, v in zip(ours.edges, ours.edges[1:]):
            assert reference.getEdge(v) in reference.getEdge(u).getAllowedOutgoing("passenger")


def test_shortest_paths_agree_with_sumolib_on_a_generated_grid(grid_net_file):
    check_against_sumolib(grid_net_file, 60, seed=1)


@pytest.mark.parametrize("relative", [
    "resco/grid4x4/grid4x4.net.xml",
    "resco/cologne3/cologne3.net.xml",
    "hangzhou4x4/hangzhou_4x4_gudang_18041610_1h.net.xml",
])
def test_shortest_paths_agree_with_sumolib_on_the_papers_nets(shared, relative):
    check_against_sumolib(shared / "data" / relative, 25, seed=2)


def test_k_shortest_routes_are_routes_sumo_accepts(grid_net_file):
    net = dynroute.read_sumo_net(str(grid_net_file))
    reference = sumolib.net.readNet(str(grid_net_file))
    first, last = net.edges[0], net.edges[-1]
    routes = dynroute.KShortestPaths(net).paths(first, last, k=8)
    assert len(routes) == 8
    assert len({tuple(p.edges) for p in routes}) == 8
    times = net.free_flow_times()
    for p in routes:
        assert (p.edges[0], p.edges[-1]) == (first, last)
        assert p.edges == net.route(p.nodes.tolist())
        assert p.cost == pytest.approx(float(np.sum(times[p.arcs])))
        for u, v in zip(p.edges, p.edges[1:]):
            assert reference.getEdge(v) in reference.getEdge(u).getOutgoing()
        assert [net.turn(u, v) for u, v in zip(p.edges, p.edges[1:])] == p.arcs.tolist()


def test_alternatives_on_a_sumo_net_use_edge_ids_and_lengths(grid_net_file):
    net = dynroute.read_sumo_net(str(grid_net_file))
    first, last = net.edges[0], net.edges[-1]
    lengths = net.turn_lengths()
    found = dynroute.Alternatives(net).paths(first, last, k=3, theta=0.3, lengths=lengths)
    assert len(found) >= 2
    for i, p in enumerate(found.paths):
        for j, q in enumerate(found.paths[:i]):
            shared = set(p.arcs.tolist()) & set(q.arcs.tolist())
            shorter = min(lengths[p.arcs].sum(), lengths[q.arcs].sum())
            assert found.similarity[i, j] == pytest.approx(lengths[list(shared)].sum() / shorter)
            assert found.similarity[i, j] <= 0.3 + 1e-12


def test_free_flow_times_are_the_default_weights_and_follow_speed_limits(grid_net_file):
    net = dynroute.read_sumo_net(str(grid_net_file))
    reference = sumolib.net.readNet(str(grid_net_file))
    assert np.array_equal(net.weights, net.free_flow_times())
    heads = net.heads
    for arc in range(0, net.num_arcs, 7):
        entered = reference.getEdge(net.edge(int(heads[arc])))
        # The turn's time is at least the entered edge at its speed limit (plus the junction).
        assert net.weights[arc] >= entered.getLength() / entered.getSpeed() - 1e-9


def test_vehicle_classes_select_edges(tmp_path, grid_net_file):
    text = grid_net_file.read_text()
    bus_only = text.replace('<lane id="A0B0_0" index="0"', '<lane id="A0B0_0" index="0" allow="bus"')
    assert bus_only != text, "the generated grid has no edge A0B0"
    path = tmp_path / "bus.net.xml"
    path.write_text(bus_only)
    cars, buses = dynroute.read_sumo_net(str(path)), dynroute.read_sumo_net(str(path), "bus")
    assert "A0B0" not in cars.edges and "A0B0" in buses.edges
    assert "bus" in repr(buses) and buses.vclass == "bus"
