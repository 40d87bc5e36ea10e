"""dynroute.TravelTimes: the signal waits against the traffic-light plans sumolib reads, the
smoothing against its formula over random observations, weights() against time() turn by turn,
and its searches against a Dijkstra in Python; bad arguments named."""

import heapq
import math

import pytest

import dynroute

from conftest import needs

try:
    import sumolib
except ImportError:
    sumolib = None


@pytest.fixture(scope="module")
def grid(grid_net_file):
    needs("sumolib (apt-get install sumo-tools)", sumolib is not None)
    return dynroute.read_sumo_net(str(grid_net_file)), sumolib.net.readNet(
        str(grid_net_file), withInternal=True, withPrograms=True)


def passes(state):
    return state in "GgsoO"


def plan_waits(sumo_net):
    """(from edge, to edge) -> the r^2 / 2C of each of its connections' links (lane to lane), from
    their light's program."""
    waits = {}
    for tls in sumo_net.getTrafficLights():
        program = next(iter(tls.getPrograms().values()))
        phases = program.getPhases()
        cycle = sum(p.duration for p in phases)
        for in_lane, out_lane, link in tls.getConnections():
            green = sum(p.duration for p in phases if passes(p.state[link]))
            red = cycle - green
            key = (in_lane.getEdge().getID(), out_lane.getEdge().getID())
            waits.setdefault(key, []).append(red * red / (2 * cycle))
    return waits


def test_signal_waits_are_the_plans_expected_red_wait(grid):
    net, sumo_net = grid
    times = dynroute.TravelTimes(net)
    waits = plan_waits(sumo_net)
    checked = 0
    for f in net.edges:
        for t in net.edges:
            if net.turn(f, t) is None:
                continue
            want = waits.get((f, t), [0.0])
            assert times.static_signal_wait(f, t) in [pytest.approx(w) for w in want], (f, t)
            assert times.signalised(f, t) == ((f, t) in waits)
            checked += (f, t) in waits
    assert checked > 20


def test_smoothing_follows_its_formula(grid, rng):
    net, _ = grid
    weight = 0.3
    times = dynroute.TravelTimes(net, adaptation_weight=weight)
    for edge in rng.sample(net.edges, 8):
        length, free = times.length(edge), times.free_flow_edge_time(edge)
        limit = length / free
        want = None
        assert not times.observed(edge) and times.edge_time(edge) == pytest.approx(free)
        for _ in range(6):
            kind = rng.choice(["speed", "time", "empty", "no vehicles", "zero time"])
            if kind == "speed":
                speed = rng.uniform(0.0, 2 * limit)
                times.observe(edge, mean_speed=speed, vehicles=3.0)
                now = length / max(0.1, min(speed, limit))
            elif kind == "time":
                now = rng.uniform(1.0, 200.0)
                times.observe(edge, travel_time=now, mean_speed=1.0)  # the time wins
            elif kind == "no vehicles":  # a speed over no vehicles says nothing: free flow
                times.observe(edge, mean_speed=rng.uniform(0.5, 5.0), vehicles=0.0)
                now = free
            elif kind == "zero time":  # no measured time: the speed decides
                speed = rng.uniform(0.5, limit)
                times.observe(edge, travel_time=0.0, mean_speed=speed, vehicles=1.0)
                now = length / speed
            else:
                times.observe(edge)
                now = free
            want = now if want is None else weight * want + (1 - weight) * now
            assert times.edge_time(edge) == pytest.approx(want)
        assert times.observed(edge)
    times.reset()
    assert all(times.edge_time(e) == pytest.approx(times.free_flow_edge_time(e)) for e in net.edges)


def smoothed(values, weight):
    """The turn-queue smoothing: each interval's excess clamped at 0 (None: 0), then folded in."""
    q = None
    for x in values:
        now = max(0.0, x if x is not None else 0.0)
        q = now if q is None else weight * q + (1 - weight) * now
    return q


def test_a_turns_time_is_its_parts_and_weights_hold_every_turn(grid, rng):
    net, _ = grid
    weight = 0.4
    times = dynroute.TravelTimes(net, adaptation_weight=weight)
    turns = [(f, t) for f in net.edges for t in net.edges if net.turn(f, t) is not None]
    # The junction's own time, read before any observation: free flow and the plan's waits.
    junction = {ft: times.time(*ft) - times.free_flow_edge_time(ft[1]) -
                times.static_signal_wait(*ft) for ft in turns}
    assert all(j >= 0 for j in junction.values()) and any(j > 0 for j in junction.values())
    for edge in rng.sample(net.edges, 10):
        times.observe(edge, mean_speed=rng.uniform(0.5, 10.0), vehicles=2.0)
    excesses = {}
    for ft in rng.sample(turns, 10):
        excesses[ft] = [rng.choice([None, rng.uniform(-5.0, 30.0)]) for _ in range(4)]
        for x in excesses[ft]:
            times.observe_turn(*ft, x)
    live = {ft for ft in rng.sample(turns, 12) if times.signalised(*ft)}
    assert live
    for ft in live:
        times.set_live_signal_wait(*ft, 12.5)
    weights = times.weights()
    assert weights.dtype.name == "float64" and len(weights) == net.num_arcs
    for ft in turns:
        queue = smoothed(excesses[ft], weight) if ft in excesses else 0.0
        wait = 12.5 if ft in live else times.static_signal_wait(*ft)
        assert times.turn_queue(*ft) == pytest.approx(queue)
        assert times.signal_wait(*ft) == pytest.approx(wait)
        parts = junction[ft] + times.edge_time(ft[1]) + wait + queue
        assert times.time(*ft) == pytest.approx(parts)
        assert weights[net.turn(*ft)] == times.time(*ft)
    back = next(iter(live))
    times.set_live_signal_wait(*back, -1.0)
    assert times.signal_wait(*back) == times.static_signal_wait(*back) != 12.5


def dijkstra(net, weights, source):
    dist = {source: 0.0}
    heap = [(0.0, source)]
    while heap:
        d, v = heapq.heappop(heap)
        if d > dist[v]:
            continue
        for t in net.edges:
            arc = net.turn(v, t)
            if arc is not None and d + weights[arc] < dist.get(t, math.inf):
                dist[t] = d + weights[arc]
                heapq.heappush(heap, (dist[t], t))
    return dist


def test_weights_drive_the_searches(grid, rng):
    net, _ = grid
    times = dynroute.TravelTimes(net)
    for edge in rng.sample(net.edges, 12):
        times.observe(edge, mean_speed=0.5, vehicles=4.0)  # jams
    weights = times.weights()
    search = dynroute.ShortestPaths(net)
    for source in rng.sample(net.edges, 4):
        want = dijkstra(net, weights, source)
        for target, d in want.items():
            path = search.path(source, target, weights=weights)
            assert path.cost == pytest.approx(d)
            assert path.edges[0] == source and path.edges[-1] == target


def test_expected_red_wait():
    assert dynroute.expected_red_wait(90.0, 30.0) == pytest.approx(60.0 ** 2 / 180.0)
    assert dynroute.expected_red_wait(60.0, 60.0) == 0.0
    with pytest.raises(dynroute.InvalidArgument, match="cycle 60.000000 and green 70.000000"):
        dynroute.expected_red_wait(60.0, 70.0)


@pytest.mark.parametrize("call,error,message", [
    (lambda n: dynroute.TravelTimes(dynroute.grid(2, 2)), dynroute.InvalidArgument,
     "the graph is no SumoNet"),
    (lambda n: dynroute.TravelTimes(None), dynroute.InvalidArgument, "net is None"),
    (lambda n: dynroute.TravelTimes(n, adaptation_weight=1.0), dynroute.InvalidArgument,
     "adaptation_weight 1.000000 is outside [0, 1)"),
    (lambda n: dynroute.TravelTimes(n, min_speed=0.0), dynroute.InvalidArgument,
     "min_speed 0.000000 must be > 0"),
    (lambda n: dynroute.TravelTimes(n).observe("nowhere"), dynroute.UnknownId,
     "unknown edge id 'nowhere'"),
    (lambda n: dynroute.TravelTimes(n).observe(n.edges[0], mean_speed=math.inf),
     dynroute.InvalidArgument, "mean_speed inf"),
    (lambda n: dynroute.TravelTimes(n).time(n.edges[0], n.edges[0]), dynroute.InvalidArgument,
     "TravelTimes.time: no turn from edge '%s' to '%s'"),
    (lambda n: dynroute.TravelTimes(n).observe_turn(*first_turn(n), math.nan),
     dynroute.InvalidArgument, "excess NaN is not finite"),
    (lambda n: dynroute.TravelTimes(n).set_live_signal_wait(*first_turn(n), math.inf),
     dynroute.InvalidArgument, "wait inf is not finite"),
    (lambda n: dynroute.TravelTimes(n).edge_time(10 ** 6), dynroute.InvalidArgument,
     "TravelTimes.edge_time 1000000 is out of range [0, %d)"),
])
def test_bad_input_is_named(grid, call, error, message):
    net, _ = grid
    if "%s" in message:
        message = message % (net.edges[0], net.edges[0])
    elif "%d" in message:
        message = message % net.num_nodes
    with pytest.raises(error) as caught:
        call(net)
    assert message in str(caught.value)


def first_turn(net):
    return next((f, t) for f in net.edges for t in net.edges if net.turn(f, t) is not None)

