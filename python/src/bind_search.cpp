// The query objects: dynroute.ShortestPaths (Dijkstra), dynroute.KShortestPaths (exact k shortest
// simple paths) and dynroute.Alternatives (k paths of limited overlap). Each is bound to a Graph,
// owns its C++ query objects (one per distance type, made on first use), and releases the GIL
// while it searches.
#include <pybind11/stl.h>

#include <limits>
#include <string>

#include "dynroute/ksp/alternatives.hpp"
#include "dynroute/ksp/k_shortest_paths.hpp"
#include "dynroute/search/dijkstra.hpp"
#include "graph.hpp"

namespace dynroute::python {
namespace {

class ShortestPaths {
 public:
  explicit ShortestPaths(std::shared_ptr<Graph> g)
      : g_(bound_graph(std::move(g), "ShortestPaths")) {}

  py::object path(const py::handle& source, const py::handle& target, const py::object& weights) {
    InUse in_use(busy_, "ShortestPaths.path");
    const MetricArg w = metric_arg(*g_, weights, "ShortestPaths.path: weights");
    const NodeId s = node_arg(*g_, source, "ShortestPaths.path: source");
    const NodeId t = node_arg(*g_, target, "ShortestPaths.path: target");
    return std::visit([&](const auto& m) { return path_on(m, s, t); }, w.metric);
  }

  py::array_t<double> distances(const py::handle& source, const py::object& weights) {
    InUse in_use(busy_, "ShortestPaths.distances");
    const MetricArg w = metric_arg(*g_, weights, "ShortestPaths.distances: weights");
    const NodeId s = node_arg(*g_, source, "ShortestPaths.distances: source");
    return std::visit([&](const auto& m) { return distances_on(m, s); }, w.metric);
  }

 private:
  template <class W>
  py::object path_on(const W& w, NodeId s, NodeId t) {
    using Dist = distance_for_t<W>;
    auto& q = queries_.get<Dist>(g_->digraph());
    bool reached = false;
    {
      py::gil_scoped_release release;
      reached = q.run(w, s, t);
    }
    if (!reached) return py::none();
    const Path<Dist> p = q.path();
    return py::cast(to_py_path(*g_, PathView<Dist>{p.nodes, p.arcs, p.cost}));
  }

  template <class W>
  py::array_t<double> distances_on(const W& w, NodeId s) {
    using Dist = distance_for_t<W>;
    auto& q = queries_.get<Dist>(g_->digraph());
    const std::size_t n = g_->digraph().num_nodes();
    py::array_t<double> out(static_cast<py::ssize_t>(n));
    double* d = out.mutable_data();
    py::gil_scoped_release release;
    q.grow_tree(w, s);
    for (std::uint32_t v = 0; v < n; ++v) {
      d[v] = q.reached(NodeId(v)) ? static_cast<double>(q.distance(NodeId(v)))
                                  : std::numeric_limits<double>::infinity();
    }
    return out;
  }

  GraphPtr g_;
  ByDistance<Dijkstra<StaticDigraph, std::int64_t>, Dijkstra<StaticDigraph, double>> queries_;
  std::mutex busy_;
};

template <class View>
py::list py_paths(const Graph& g, const View& view) {
  py::list out;
  for (std::size_t i = 0; i < view.size(); ++i) out.append(to_py_path(g, view[i]));
  return out;
}

class KShortestPaths {
 public:
  explicit KShortestPaths(std::shared_ptr<Graph> g)
      : g_(bound_graph(std::move(g), "KShortestPaths")) {}

  py::list paths(const py::handle& source, const py::handle& target, std::size_t k,
                 const py::object& weights) {
    InUse in_use(busy_, "KShortestPaths.paths");
    const MetricArg w = metric_arg(*g_, weights, "KShortestPaths.paths: weights");
    const NodeId s = node_arg(*g_, source, "KShortestPaths.paths: source");
    const NodeId t = node_arg(*g_, target, "KShortestPaths.paths: target");
    return std::visit([&](const auto& m) { return paths_on(m, s, t, k); }, w.metric);
  }

 private:
  template <class W>
  py::list paths_on(const W& w, NodeId s, NodeId t, std::size_t k) {
    using Dist = distance_for_t<W>;
    auto& q = queries_.get<Dist>(g_->digraph());
    KShortestPathsView<Dist> view;
    {
      py::gil_scoped_release release;
      view = q.run(w, s, t, k);
    }
    return py_paths(*g_, view);
  }

  GraphPtr g_;
  ByDistance<KShortestPathsQuery<StaticDigraph, std::int64_t>,
             KShortestPathsQuery<StaticDigraph, double>>
      queries_;
  std::mutex busy_;
};

// What Alternatives.paths returns: the paths, each one's stretch, the pairwise similarity.
struct AlternativeSet {
  py::list paths;
  py::array_t<double> stretch;
  py::array_t<double> similarity;
  std::size_t searches = 0;
  bool budget_exhausted = false;
};

template <class Dist>
AlternativeSet to_alternative_set(const Graph& g, const AlternativesView<Dist>& view) {
  const auto n = static_cast<py::ssize_t>(view.size());
  AlternativeSet out{py_paths(g, view), py::array_t<double>(n), py::array_t<double>({n, n}),
                     view.searches(), view.budget_exhausted()};
  auto stretch = out.stretch.mutable_unchecked<1>();
  auto similarity = out.similarity.mutable_unchecked<2>();
  for (py::ssize_t i = 0; i < n; ++i) {
    stretch(i) = view.stretch(static_cast<std::size_t>(i));
    for (py::ssize_t j = 0; j < n; ++j) {
      similarity(i, j) = view.similarity(static_cast<std::size_t>(i), static_cast<std::size_t>(j));
    }
  }
  return out;
}

class AlternativePaths {
 public:
  explicit AlternativePaths(std::shared_ptr<Graph> g)
      : g_(bound_graph(std::move(g), "Alternatives")) {}

  AlternativeSet paths(const py::handle& source, const py::handle& target, std::size_t k,
                       double theta, const std::string& method, double max_stretch,
                       const py::object& weights, const py::object& lengths) {
    InUse in_use(busy_, "Alternatives.paths");
    AlternativesOptions o;
    o.k = k;
    o.theta = theta;
    o.method = parse_alternatives_method(method);
    o.max_stretch = max_stretch;
    const MetricArg w = metric_arg(*g_, weights, "Alternatives.paths: weights");
    const NodeId s = node_arg(*g_, source, "Alternatives.paths: source");
    const NodeId t = node_arg(*g_, target, "Alternatives.paths: target");
    if (lengths.is_none()) {
      return std::visit([&](const auto& m) { return paths_on(m, m, s, t, o); }, w.metric);
    }
    const MetricArg l = real_metric_arg(*g_, lengths, "Alternatives.paths: lengths");
    const auto& length = std::get<ArrayMetric<double>>(l.metric);
    return std::visit([&](const auto& m) { return paths_on(m, length, s, t, o); }, w.metric);
  }

 private:
  template <class W, class L>
  AlternativeSet paths_on(const W& w, const L& length, NodeId s, NodeId t,
                          const AlternativesOptions& o) {
    using Dist = distance_for_t<W>;
    auto& q = queries_.get<Dist>(g_->digraph());
    std::optional<AlternativesView<Dist>> view;
    {
      py::gil_scoped_release release;
      view.emplace(q.run(w, length, s, t, o));
    }
    return to_alternative_set(*g_, *view);
  }

  GraphPtr g_;
  ByDistance<AlternativesQuery<StaticDigraph, std::int64_t>,
             AlternativesQuery<StaticDigraph, double>>
      queries_;
  std::mutex busy_;
};

void bind_shortest_paths(py::module_& m) {
  py::class_<ShortestPaths>(m, "ShortestPaths", R"doc(
Dijkstra's shortest paths as a reusable query object bound to a graph (its scratch is kept
between queries and reset in proportion to what the last one touched).

Sources and targets are node ids, or on a SumoNet SUMO edge ids. `weights` is a numpy array by arc
id (uint32 or float64 arrays are read in place, others converted), None for the graph's own.

>>> g = dynroute.Graph(3, tails=[0, 1, 0], heads=[1, 2, 2], weights=[1.0, 1.0, 5.0])
>>> sp = dynroute.ShortestPaths(g)
>>> sp.path(0, 2).cost, sp.distances(0).tolist()
(2.0, [0.0, 1.0, 2.0])
>>> sp.path(0, 2, weights=np.array([1.0, 0.5, 9.0])).cost   # by arc id: 0->1, 0->2, 1->2
0.5
)doc")
      .def(py::init<std::shared_ptr<Graph>>(), py::arg("graph"))
      .def("path", &ShortestPaths::path, py::arg("source"), py::arg("target"),
           py::arg("weights") = py::none(),
           "The shortest path from source to target (a Path), or None if target is unreachable.")
      .def("distances", &ShortestPaths::distances, py::arg("source"),
           py::arg("weights") = py::none(),
           "The distance from source to every node (float64 array by node; inf if unreachable).");
}

void bind_k_shortest_paths(py::module_& m) {
  py::class_<KShortestPaths>(m, "KShortestPaths", R"doc(
The k shortest simple (loopless) paths, exactly (Yen's problem; the method is in
include/dynroute/ksp/k_shortest_paths.hpp), as a reusable query object bound to a graph.

>>> g = dynroute.Graph(3, tails=[0, 1, 0], heads=[1, 2, 2], weights=[1.0, 1.0, 5.0])
>>> ksp = dynroute.KShortestPaths(g)
>>> [p.cost for p in ksp.paths(0, 2, k=2)]
[2.0, 5.0]
)doc")
      .def(py::init<std::shared_ptr<Graph>>(), py::arg("graph"))
      .def("paths", &KShortestPaths::paths, py::arg("source"), py::arg("target"), py::arg("k"),
           py::arg("weights") = py::none(),
           "The first k simple paths from source to target in non-decreasing cost (fewer if there "
           "are fewer), as a list of Path.");
}

void bind_alternatives(py::module_& m) {
  py::class_<AlternativeSet>(m, "AlternativeSet", R"doc(
What Alternatives.paths returns: `paths` (the shortest first), `stretch` (each path's cost over the
shortest's), `similarity` (pairwise, shared length over the shorter path's length, 1 on the
diagonal), `searches` and `budget_exhausted`. len() is the number of paths.

>>> g = dynroute.grid(8, 8)
>>> found = dynroute.Alternatives(g).paths(0, 63, k=3, theta=0.5)
>>> len(found), found.stretch[0], bool((found.similarity <= 1.0).all())
(3, 1.0, True)
)doc")
      .def_readonly("paths", &AlternativeSet::paths, "The paths, a list of Path, shortest first.")
      .def_readonly("stretch", &AlternativeSet::stretch, "cost[i] / cost[0], a float64 array.")
      .def_readonly("similarity", &AlternativeSet::similarity,
                    "Pairwise similarity, a len(paths) x len(paths) float64 array.")
      .def_readonly("searches", &AlternativeSet::searches,
                    "Shortest-path searches run (esx, penalty) or paths examined (exact_filter).")
      .def_readonly("budget_exhausted", &AlternativeSet::budget_exhausted,
                    "exact_filter only: whether it stopped at its budget of examined paths.")
      .def("__len__", [](const AlternativeSet& a) { return a.paths.size(); });
  py::class_<AlternativePaths>(m, "Alternatives", R"doc(
Up to k paths that differ: the shortest, then paths whose pairwise similarity (shared length over
the shorter one's length) is at most theta and whose cost is at most max_stretch times the
shortest's. Methods: "esx" (edge-subset exclusion, the default), "penalty", "exact_filter" (the
exact answer by walking the k shortest paths). A reusable query object bound to a graph.

>>> g = dynroute.Graph(3, tails=[0, 1, 0], heads=[1, 2, 2], weights=[1.0, 1.0, 5.0])
>>> found = dynroute.Alternatives(g).paths(0, 2, k=2, theta=0.5)
>>> [p.nodes.tolist() for p in found.paths], found.stretch.tolist()
([[0, 1, 2], [0, 2]], [1.0, 2.5])
>>> found.similarity.tolist()
[[1.0, 0.0], [0.0, 1.0]]
)doc")
      .def(py::init<std::shared_ptr<Graph>>(), py::arg("graph"))
      .def("paths", &AlternativePaths::paths, py::arg("source"), py::arg("target"),
           py::arg("k") = 3, py::arg("theta") = 0.5, py::arg("method") = "esx",
           py::arg("max_stretch") = 10.0, py::arg("weights") = py::none(),
           py::arg("lengths") = py::none(),
           "The alternatives from source to target (an AlternativeSet). Similarity is measured "
           "with `lengths` (by arc id; default: the weights).");
}

}  // namespace

void bind_search(py::module_& m) {
  bind_shortest_paths(m);
  bind_k_shortest_paths(m);
  bind_alternatives(m);
}

}  // namespace dynroute::python
