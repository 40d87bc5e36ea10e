"""Bad arguments from Python raise dynroute's exceptions (ValueError where the value is wrong,
TypeError where pybind11 cannot convert it) with a message naming the value; none crashes the
interpreter. The Python side of tests/test_bad_input.cpp."""

import math
import threading

import numpy as np
import pytest

import dynroute
from oracle import SCRIPTS


@pytest.fixture
def triangle():
    return dynroute.Graph(3, [0, 1, 0], [1, 2, 2], [1.0, 1.0, 5.0])


@pytest.fixture
def tiny():
    return dynroute.read_sumo_net(str(SCRIPTS / "tiny.net.xml"))


def test_the_exception_classes_are_what_python_code_expects():
    assert issubclass(dynroute.InvalidArgument, ValueError)
    assert issubclass(dynroute.InvalidArgument, dynroute.Error)
    assert issubclass(dynroute.UnknownId, dynroute.InvalidArgument)
    assert issubclass(dynroute.ParseError, dynroute.Error)
    assert issubclass(dynroute.Error, RuntimeError)
    assert not issubclass(dynroute.ParseError, ValueError)


# (call, exception, a piece of the message that names the value)
GRAPH_CASES = [
    (lambda g: dynroute.ShortestPaths(g).path(0, 3), dynroute.InvalidArgument,
     "target 3 is out of range [0, 3)"),
    (lambda g: dynroute.ShortestPaths(g).path(-1, 2), dynroute.InvalidArgument,
     "source -1 is out of range"),
    (lambda g: dynroute.ShortestPaths(g).path(True, 2), dynroute.InvalidArgument,
     "expected a node id (int), got <class 'bool'>"),
    (lambda g: dynroute.ShortestPaths(g).path(0.5, 2), dynroute.InvalidArgument,
     "expected a node id (int), got <class 'float'>"),
    (lambda g: dynroute.ShortestPaths(g).path("A", 2), dynroute.InvalidArgument,
     "source 'A': this graph has no edge names"),
    (lambda g: dynroute.ShortestPaths(g).distances(0, weights=[1.0, 2.0]),
     dynroute.InvalidArgument, "expected one value per arc (3), got shape (2,)"),
    (lambda g: dynroute.ShortestPaths(g).path(0, 2, weights=np.ones((3, 1))),
     dynroute.InvalidArgument, "got shape (3, 1)"),
    (lambda g: dynroute.ShortestPaths(g).path(0, 2, weights=np.array(["a", "b", "c"])),
     dynroute.InvalidArgument, "is not numeric"),
    (lambda g: dynroute.ShortestPaths(g).path(0, 2, weights=np.array([1.0, -2.0, 1.0])),
     dynroute.InvalidArgument, "arc 1 has weight -2"),
    (lambda g: dynroute.ShortestPaths(g).path(0, 2, weights=np.array([math.nan, 1.0, 1.0])),
     dynroute.InvalidArgument, "arc 0 has weight NaN"),
    (lambda g: dynroute.ShortestPaths(g).path(0, 2, weights="fast"), dynroute.InvalidArgument,
     "expected a numpy array (or sequence) of 3 numbers, got <class 'str'>"),
    (lambda g: dynroute.KShortestPaths(g).paths(0, 2, 0), dynroute.InvalidArgument,
     "k is 0; ask for at least one path"),
    (lambda g: dynroute.KShortestPaths(g).paths(0, 2, -1), TypeError, "incompatible"),
    (lambda g: dynroute.Alternatives(g).paths(0, 2, theta=1.5), dynroute.InvalidArgument,
     "theta 1.500000 is outside [0, 1]"),
    (lambda g: dynroute.Alternatives(g).paths(0, 2, k=65), dynroute.InvalidArgument,
     "k 65 exceeds the maximum of 64"),
    (lambda g: dynroute.Alternatives(g).paths(0, 2, method="fastest"),
     dynroute.InvalidArgument, "unknown alternatives method 'fastest'"),
    (lambda g: dynroute.Alternatives(g).paths(0, 2, max_stretch=0.5),
     dynroute.InvalidArgument, "max_stretch 0.500000 is below 1"),
    (lambda g: dynroute.ShortestPaths(g).path(2**70, 0), dynroute.InvalidArgument,
     "source 1180591620717411303424 is out of range [0, 3)"),
    (lambda g: dynroute.ShortestPaths(g).path(0, np.int64(-2)), dynroute.InvalidArgument,
     "target -2 is out of range"),
    (lambda g: dynroute.KShortestPaths(None), dynroute.InvalidArgument,
     "KShortestPaths: graph is None"),
    (lambda g: dynroute.CallablePolicy(3, "x"), dynroute.InvalidArgument,
     "CallablePolicy: expected a callable, got <class 'int'>"),
    (lambda g: dynroute.Alternatives(g).paths(0, 2, lengths=[1.0]), dynroute.InvalidArgument,
     "Alternatives.paths: lengths: expected one value per arc"),
    (lambda g: dynroute.random_reachable_pairs(dynroute.Graph(1, [], []), 3),
     dynroute.InvalidArgument, "need at least two"),
    (lambda g: g.out_arcs(9), dynroute.InvalidArgument, "out_arcs: node 9 is out of range"),
    (lambda g: dynroute.Graph(2, [0, 1], [1]), dynroute.InvalidArgument, "2 tails but 1 heads"),
    (lambda g: dynroute.Graph(2, [0], [2]), dynroute.InvalidArgument,
     "arc 0 has endpoint 2, out of range [0, 2)"),
    (lambda g: dynroute.Graph(2, [0], [1], [1.0, 2.0]), dynroute.InvalidArgument,
     "1 arcs but 2 weights"),
    (lambda g: dynroute.ShortestPaths(None), dynroute.InvalidArgument,
     "ShortestPaths: graph is None"),
    (lambda g: dynroute.Alternatives(None), dynroute.InvalidArgument,
     "Alternatives: graph is None"),
    (lambda g: dynroute.KShortestPaths("net.xml"), TypeError, "incompatible"),
]


@pytest.mark.parametrize("call,exception,message", GRAPH_CASES)
def test_bad_graph_arguments(triangle, call, exception, message):
    with pytest.raises(exception) as caught:
        call(triangle)
    assert message in str(caught.value)


SUMO_CASES = [
    (lambda n: dynroute.ShortestPaths(n).path("E0", "nowhere"), dynroute.UnknownId,
     "unknown edge id 'nowhere'"),
    (lambda n: n.node("E7"), dynroute.UnknownId, "unknown edge id 'E7'"),
    (lambda n: n.edge(2), dynroute.InvalidArgument, "SumoNet.edge 2 is out of range [0, 2)"),
    (lambda n: n.route([0, 5]), dynroute.InvalidArgument, "SumoNet.route 5 is out of range"),
    (lambda n: n.turn("E0", 1.5), dynroute.InvalidArgument, "or an edge id (str)"),
    (lambda n: dynroute.read_sumo_net(str(SCRIPTS / "tiny.net.xml"), vclass="hovercraft"),
     dynroute.InvalidArgument, "vclass 'hovercraft' is not a SUMO vehicle class"),
]


@pytest.mark.parametrize("call,exception,message", SUMO_CASES)
def test_bad_sumo_arguments(tiny, call, exception, message):
    with pytest.raises(exception) as caught:
        call(tiny)
    assert message in str(caught.value)


def test_numpy_integers_are_node_ids(triangle):
    pairs = dynroute.random_reachable_pairs(triangle, 2, seed=1)
    sp = dynroute.ShortestPaths(triangle)
    assert sp.path(*pairs[0]).nodes[0] == pairs[0][0]
    assert sp.path(np.int64(0), np.uint32(2)).cost == 2.0


def test_the_graphs_own_arrays_are_read_only(triangle):
    for array in (triangle.weights, triangle.arc_of_input):
        with pytest.raises(ValueError, match="read-only"):
            array[0] = 7
    assert triangle.weights.tolist() == [1.0, 5.0, 1.0]


def test_unknown_id_says_what_and_which(tiny):
    with pytest.raises(dynroute.UnknownId) as caught:
        tiny.node("E9")
    assert (caught.value.kind, caught.value.id) == ("edge", "E9")


def test_an_edge_the_class_may_not_use_is_named(tmp_path):
    text = (SCRIPTS / "tiny.net.xml").read_text().replace(
        'id="E1_0" index="0"', 'id="E1_0" index="0" allow="bus"')
    path = tmp_path / "bus_lane.net.xml"
    path.write_text(text)
    net = dynroute.read_sumo_net(str(path))
    with pytest.raises(dynroute.InvalidArgument, match="edge 'E1' has no lane that admits"):
        dynroute.ShortestPaths(net).path("E0", "E1")


@pytest.mark.parametrize("reader,text,line,message", [
    (dynroute.read_dimacs, "p sp 2 1\na 1 3 4\n", 2, "node id 3 is out of range [1, 2]"),
    (dynroute.read_dimacs, "p sp 2 1\na 1 2\n", 2, "malformed"),
    (dynroute.read_dimacs, "a 1 2 3\n", 1, "'a' line before the problem line"),
    (dynroute.read_dimacs, "p sp 2 1\na 1 2 -4\n", 2, "-4"),
    (dynroute.read_pace, "p tw 2 1\n1 2 3\n", 2, "malformed edge line"),
    (dynroute.read_sumo_net, "<net><edge id='e' from='a'>", 1, "malformed XML"),
])
def test_malformed_files_raise_parse_error_with_file_and_line(tmp_path, reader, text, line,
                                                              message):
    path = tmp_path / "bad.txt"
    path.write_text(text)
    with pytest.raises(dynroute.ParseError) as caught:
        reader(str(path))
    assert caught.value.source == str(path)
    assert caught.value.line == line
    assert str(caught.value).startswith(f"{path}:{line}: ")
    assert message in str(caught.value)


def test_missing_file_is_a_parse_error_of_the_whole_file(tmp_path):
    with pytest.raises(dynroute.ParseError) as caught:
        dynroute.read_sumo_net(str(tmp_path / "absent.net.xml"))
    assert caught.value.line == 0
    assert "absent.net.xml" in str(caught.value)


LONG_QUERIES = {
    "KShortestPaths.paths": (dynroute.KShortestPaths, lambda q, g: q.paths(0, g.num_nodes - 1, 50),
                             lambda q: q.paths(0, 1, 1)),
    "ShortestPaths.distances": (dynroute.ShortestPaths,
                                lambda q, g: [q.distances(0) for _ in range(20)],
                                lambda q: q.path(0, 1)),
    "Alternatives.paths": (dynroute.Alternatives,
                           lambda q, g: q.paths(0, g.num_nodes - 1, k=20, method="penalty"),
                           lambda q: q.paths(0, 1, k=1)),
}


@pytest.mark.parametrize("name", sorted(LONG_QUERIES))
def test_a_query_object_used_from_two_threads_at_once_raises_not_races(name):
    make, long_call, short_call = LONG_QUERIES[name]
    g = dynroute.grid(400, 400)
    query = make(g)
    refusals, started = [], threading.Event()

    def long_query():
        started.set()
        try:
            long_call(query, g)
        except RuntimeError as e:  # the main thread got in first: the refusal came here
            refusals.append(str(e))

    worker = threading.Thread(target=long_query)
    worker.start()
    started.wait()
    # While the worker runs (the GIL released), the same object refuses a second query in
    # whichever thread comes second; a query object of its own works.
    while worker.is_alive() and not refusals:
        try:
            short_call(query)
        except RuntimeError as e:
            refusals.append(str(e))
    own = short_call(make(g))
    worker.join()
    assert own is not None
    assert refusals and "running in another thread" in refusals[0]
