// dynroute.Graph, dynroute.Path and the graph readers (DIMACS, PACE, the generated grid).
#include <pybind11/stl.h>

#include <cmath>
#include <string>

#include "dynroute/io/grid.hpp"
#include "dynroute/io/text_graph.hpp"
#include "dynroute/search/random_pairs.hpp"
#include "graph.hpp"

namespace dynroute::python {
namespace {

std::string describe_dtype(const py::array& a) { return py::str(a.dtype()).cast<std::string>(); }

// The array, one-dimensional with one value per arc, or InvalidArgument naming `what`.
py::array per_arc_array(const Graph& g, const py::object& values, const char* what) {
  const bool text = py::isinstance<py::str>(values) || py::isinstance<py::bytes>(values);
  if (text || (!py::isinstance<py::array>(values) && !py::isinstance<py::sequence>(values))) {
    throw InvalidArgument(std::string(what) + ": expected a numpy array (or sequence) of " +
                          std::to_string(g.digraph().num_arcs()) + " numbers, got " +
                          py::str(py::type::of(values)).cast<std::string>());
  }
  py::array a = py::array::ensure(values);
  if (!a) throw py::error_already_set();
  if (a.ndim() != 1 || static_cast<std::size_t>(a.size()) != g.digraph().num_arcs()) {
    throw InvalidArgument(std::string(what) + ": expected one value per arc (" +
                          std::to_string(g.digraph().num_arcs()) + "), got shape " +
                          py::str(a.attr("shape")).cast<std::string>());
  }
  const char kind = a.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u') {
    throw InvalidArgument(std::string(what) + ": dtype " + describe_dtype(a) + " is not numeric");
  }
  return a;
}

bool in_place(const py::array& a) { return (a.flags() & py::array::c_style) != 0; }

}  // namespace

MetricArg metric_arg(const Graph& g, const py::object& weights, const char* what) {
  py::array a = weights.is_none() ? g.weights() : per_arc_array(g, weights, what);
  if (in_place(a) && py::isinstance<py::array_t<std::uint32_t>>(a)) {
    return {a, ArrayMetric<std::uint32_t>{static_cast<const std::uint32_t*>(a.data())}};
  }
  return real_metric_arg(g, a, what);
}

MetricArg real_metric_arg(const Graph& g, const py::object& values, const char* what) {
  py::array a = per_arc_array(g, values, what);
  if (!(in_place(a) && py::isinstance<py::array_t<double>>(a))) {
    a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
  }
  return {a, ArrayMetric<double>{static_cast<const double*>(a.data())}};
}

NodeId node_arg(const Graph& g, const py::handle& value, const char* what) {
  if (py::isinstance<py::str>(value)) {
    if (g.road() == nullptr) {
      throw InvalidArgument(std::string(what) + " '" + value.cast<std::string>() +
                            "': this graph has no edge names (a SumoNet has); pass a node id");
    }
    return g.road()->turns.node_of(g.road()->net, value.cast<std::string>());
  }
  const std::optional<PyIndex> index = as_index(value);
  if (!index) {
    throw InvalidArgument(std::string(what) + ": expected a node id (int)" +
                          (g.road() ? " or an edge id (str)" : "") + ", got " +
                          py::str(py::type::of(value)).cast<std::string>());
  }
  const auto n = static_cast<long long>(g.digraph().num_nodes());
  if (!index->fits || index->value < 0 || index->value >= n) {
    throw InvalidArgument(std::string(what) + " " + py::str(value).cast<std::string>() +
                          " is out of range [0, " + std::to_string(n) + ")");
  }
  return NodeId(static_cast<std::uint32_t>(index->value));
}

py::object edge_names(const Graph& g, std::span<const NodeId> nodes) {
  if (g.road() == nullptr) return py::none();
  py::list out;
  for (NodeId v : nodes) out.append(g.road()->turns.sumo_id(g.road()->net, v));
  return out;
}

namespace {

std::shared_ptr<Graph> from_weighted(WeightedGraph<std::uint32_t> wg, std::uint32_t first_id) {
  py::array weights = to_numpy(wg.weight.vector());
  return std::make_shared<Graph>(std::move(wg.graph), std::move(weights), first_id);
}

std::shared_ptr<Graph> from_text(const std::string& path, bool dimacs) {
  io::TextGraph tg;
  {
    py::gil_scoped_release release;
    tg = dimacs ? io::read_dimacs(path) : io::read_pace(path);
  }
  return from_weighted(std::move(tg.weighted), tg.first_id);
}

// Graph(num_nodes, tails, heads, weights=None): arcs i = tails[i] -> heads[i]; weights by input
// arc (default 1.0 each), placed by arc id.
std::shared_ptr<Graph> from_arcs(std::size_t num_nodes, const std::vector<std::int64_t>& tails,
                                 const std::vector<std::int64_t>& heads,
                                 const std::optional<std::vector<double>>& weights) {
  if (tails.size() != heads.size()) {
    throw InvalidArgument("Graph: " + std::to_string(tails.size()) + " tails but " +
                          std::to_string(heads.size()) + " heads");
  }
  if (weights && weights->size() != tails.size()) {
    throw InvalidArgument("Graph: " + std::to_string(tails.size()) + " arcs but " +
                          std::to_string(weights->size()) + " weights");
  }
  std::vector<ArcEnds> arcs(tails.size());
  for (std::size_t i = 0; i < arcs.size(); ++i) {
    for (const std::int64_t end : {tails[i], heads[i]}) {
      if (end < 0 || end >= static_cast<std::int64_t>(num_nodes)) {
        throw InvalidArgument("Graph: arc " + std::to_string(i) + " has endpoint " +
                              std::to_string(end) + ", out of range [0, " +
                              std::to_string(num_nodes) + ")");
      }
    }
    arcs[i] = {NodeId(static_cast<std::uint32_t>(tails[i])),
               NodeId(static_cast<std::uint32_t>(heads[i]))};
  }
  std::vector<ArcId> arc_of_input;
  StaticDigraph digraph(num_nodes, arcs, &arc_of_input);
  std::vector<double> by_arc(arcs.size(), 1.0);
  std::vector<std::uint32_t> placed(arcs.size());
  for (std::size_t i = 0; i < arcs.size(); ++i) {
    if (weights) by_arc[arc_of_input[i].index()] = (*weights)[i];
    placed[i] = arc_of_input[i].value();
  }
  auto g = std::make_shared<Graph>(std::move(digraph), to_numpy(by_arc), 0);
  g->arc_of_input = to_numpy(placed);
  return g;
}

py::array_t<std::uint32_t> arc_ends(const Graph& g, bool heads) {
  const StaticDigraph& d = g.digraph();
  py::array_t<std::uint32_t> out(static_cast<py::ssize_t>(d.num_arcs()));
  auto* data = out.mutable_data();
  for (std::uint32_t a = 0; a < d.num_arcs(); ++a) {
    data[a] = (heads ? d.head(ArcId(a)) : d.tail(ArcId(a))).value();
  }
  return out;
}

py::array_t<std::uint32_t> out_arcs(const Graph& g, const py::handle& v) {
  const NodeId node = node_arg(g, v, "out_arcs: node");
  std::vector<std::uint32_t> ids;
  for (ArcId a : g.digraph().out_arcs(node)) ids.push_back(a.value());
  return to_numpy(ids);
}

py::array_t<std::uint32_t> random_pairs(const Graph& g, std::size_t count, std::uint64_t seed,
                                        const py::object& weights) {
  const MetricArg w = metric_arg(g, weights, "random_reachable_pairs: weights");
  std::vector<std::pair<NodeId, NodeId>> pairs;
  {
    py::gil_scoped_release release;
    std::visit([&](const auto& m) { pairs = random_reachable_pairs(g.digraph(), m, count, seed); },
               w.metric);
  }
  py::array_t<std::uint32_t> out({static_cast<py::ssize_t>(pairs.size()), py::ssize_t{2}});
  auto view = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    view(static_cast<py::ssize_t>(i), 0) = pairs[i].first.value();
    view(static_cast<py::ssize_t>(i), 1) = pairs[i].second.value();
  }
  return out;
}

// A view of an array the graph keeps that Python code cannot write through (a metric changed in
// place under the graph, or a broken arc mapping, would be silent).
py::array read_only(const py::array& a) {
  py::array view = a.attr("view")();
  view.attr("setflags")(py::arg("write") = false);
  return view;
}

std::string graph_repr(const Graph& g) {
  return "<dynroute.Graph: " + std::to_string(g.digraph().num_nodes()) + " nodes, " +
         std::to_string(g.digraph().num_arcs()) + " arcs, weights " + describe_dtype(g.weights()) +
         ">";
}

std::string path_repr(const PyPath& p) {
  return "<dynroute.Path: " + std::to_string(p.nodes.size()) + " nodes, cost " +
         py::repr(p.cost).cast<std::string>() + ">";
}

void bind_graph_class(py::module_& m) {
  py::class_<Graph, std::shared_ptr<Graph>>(m, "Graph", R"doc(
A directed graph: the topology every query object binds to, with the metric its source gave.

Nodes are 0, 1, ..., num_nodes - 1; arcs are numbered by tail (CSR order), so a metric is an array
with one value per arc id. Graph(num_nodes, tails, heads, weights=None) builds one from an arc
list: arc i of the input (tails[i] -> heads[i], weight weights[i], default 1.0) gets the arc id
arc_of_input[i].

>>> g = dynroute.Graph(3, tails=[0, 1, 0], heads=[1, 2, 2], weights=[1.0, 1.0, 5.0])
>>> g.num_nodes, g.num_arcs, g.arc_of_input.tolist()
(3, 3, [0, 2, 1])
)doc")
      .def(py::init(&from_arcs), py::arg("num_nodes"), py::arg("tails"), py::arg("heads"),
           py::arg("weights") = py::none())
      .def_property_readonly(
          "num_nodes", [](const Graph& g) { return g.digraph().num_nodes(); }, "Number of nodes.")
      .def_property_readonly(
          "num_arcs", [](const Graph& g) { return g.digraph().num_arcs(); }, "Number of arcs.")
      .def_property_readonly(
          "weights", [](const Graph& g) { return read_only(g.weights()); },
          "The graph's own metric, by arc id (a read-only view): uint32 for DIMACS, PACE and grid "
          "graphs, float64 otherwise (free-flow seconds for a SumoNet). Queries use it when "
          "weights=None; pass a changed copy as weights= to use another.")
      .def_property_readonly(
          "tails", [](const Graph& g) { return arc_ends(g, false); },
          "The tail of every arc, by arc id (a new array).")
      .def_property_readonly(
          "heads", [](const Graph& g) { return arc_ends(g, true); },
          "The head of every arc, by arc id (a new array).")
      .def_property_readonly(
          "first_id", &Graph::first_id,
          "The file's id of node 0 (1 for DIMACS and PACE files; 0 otherwise): file id = node + "
          "first_id.")
      .def_property_readonly(
          "arc_of_input",
          [](const Graph& g) -> py::object {
            if (!g.arc_of_input) return py::none();
            return read_only(*g.arc_of_input);
          },
          "For a graph built from an arc list, the arc id of each input arc; else None.")
      .def("out_arcs", &out_arcs, py::arg("node"), "The ids of the arcs leaving `node`.")
      .def("__repr__", &graph_repr);
}

void bind_path_class(py::module_& m) {
  py::class_<PyPath>(m, "Path", R"doc(
A path: its nodes and arcs (numpy uint32 arrays of ids), its cost, and on a SumoNet its SUMO edge
ids (`edges`, else None). len(path) is its number of nodes.

>>> g = dynroute.Graph(3, tails=[0, 1, 0], heads=[1, 2, 2], weights=[1.0, 1.0, 5.0])
>>> p = dynroute.ShortestPaths(g).path(0, 2)
>>> p.nodes.tolist(), p.arcs.tolist(), p.cost, len(p)
([0, 1, 2], [0, 2], 2.0, 3)
)doc")
      .def_readonly("nodes", &PyPath::nodes, "Node ids, source first, target last.")
      .def_readonly("arcs", &PyPath::arcs, "Arc ids; len(arcs) == len(nodes) - 1.")
      .def_readonly(
          "cost", &PyPath::cost,
          "Sum of the metric over the arcs: int for a uint32 metric (the integer graphs' own), "
          "else float (other integer arrays are read as float64).")
      .def_readonly("edges", &PyPath::edges,
                    "On a SumoNet, the route as SUMO edge ids (what traci.vehicle.setRoute takes); "
                    "else None.")
      .def("__len__", [](const PyPath& p) { return p.nodes.size(); })
      .def("__repr__", &path_repr);
}

}  // namespace

void bind_graph(py::module_& m) {
  bind_graph_class(m);
  bind_path_class(m);
  m.def(
      "read_dimacs", [](const std::string& path) { return from_text(path, true); }, py::arg("path"),
      R"doc(
Reads a DIMACS shortest-path file (.gr, or .gr.gz): a Graph with uint32 weights and first_id 1.
Raises ParseError (with source and line) for a malformed file.

>>> g = dynroute.read_dimacs("two_islands.gr")   # c two components: 1-2 and 3
>>> g.num_nodes, g.first_id, dynroute.ShortestPaths(g).path(0, 2) is None
(3, 1, True)
)doc");
  m.def(
      "read_pace", [](const std::string& path) { return from_text(path, false); }, py::arg("path"),
      R"doc(
Reads a PACE graph file ("p tw n m", then "u v" lines; undirected, so each edge becomes two arcs):
a Graph with first_id 1 and uint32 weights from the fixed hash of the ends that grid() uses.
Raises ParseError (with source and line) for a malformed file.

>>> g = dynroute.read_pace("triangle.pace")
>>> g.num_nodes, g.num_arcs
(3, 6)
)doc");
  m.def(
      "grid",
      [](std::size_t rows, std::size_t cols) {
        return from_weighted(io::make_grid(rows, cols), 0);
      },
      py::arg("rows"), py::arg("cols"), R"doc(
The rows x cols grid of the benchmarks: node r * cols + c, arcs both ways between neighbours,
uint32 weights from a fixed hash of the ends (the same graph as `dynroute-ksp --grid RxC`).

>>> g = dynroute.grid(300, 300)
>>> g.num_nodes, g.num_arcs, g.weights.dtype
(90000, 358800, dtype('uint32'))
)doc");
  m.def("random_reachable_pairs", &random_pairs, py::arg("graph"), py::arg("count"),
        py::arg("seed") = 0, py::arg("weights") = py::none(), R"doc(
`count` (source, target) pairs, drawn uniformly with the seed and kept when the target is
reachable: an array of shape (count, 2). The same pairs as `dynroute-ksp --repeat count
--random-pairs seed` on the same graph.

>>> dynroute.random_reachable_pairs(dynroute.grid(10, 10), 4, seed=1).shape
(4, 2)
)doc");
}

}  // namespace dynroute::python
