// What the binding files share: the Python Graph (a topology with its default metric and, for a
// SUMO net, the road network), metrics read from numpy arrays in place, node arguments, the Path
// result, and the per-query-object guard against use from two threads at once.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <algorithm>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include "dynroute/core/error.hpp"
#include "dynroute/graph/static_digraph.hpp"
#include "dynroute/road/road_network.hpp"
#include "dynroute/road/turn_graph.hpp"
#include "dynroute/search/path.hpp"

namespace dynroute::python {

namespace py = pybind11;

// A SUMO net as the library keeps it, and its turn graph (the topology of a SumoNet).
struct Road {
  road::RoadNetwork net;
  road::TurnGraph turns;
};

// A topology bound to the query objects, with the metric its source gave (uint32 or float64, by
// arc id). SumoNet derives from it and adds the edge names.
class Graph {
 public:
  Graph(StaticDigraph digraph, py::array weights, std::uint32_t first_id)
      : own_(std::move(digraph)), weights_(std::move(weights)), first_id_(first_id) {}
  Graph(std::shared_ptr<const Road> road, py::array weights)
      : road_(std::move(road)), weights_(std::move(weights)) {}
  virtual ~Graph() = default;

  const StaticDigraph& digraph() const noexcept { return road_ ? road_->turns.graph : own_; }
  const Road* road() const noexcept { return road_.get(); }
  const py::array& weights() const noexcept { return weights_; }
  std::uint32_t first_id() const noexcept { return first_id_; }
  // For a graph built from an arc list: the arc id each input arc received.
  std::optional<py::array> arc_of_input;

 private:
  std::shared_ptr<const Road> road_;
  StaticDigraph own_;
  py::array weights_;
  std::uint32_t first_id_ = 0;
};

using GraphPtr = std::shared_ptr<const Graph>;

// The graph a query object binds to; pybind11 passes None as an empty pointer.
inline GraphPtr bound_graph(std::shared_ptr<Graph> g, const char* who) {
  if (!g) throw InvalidArgument(std::string(who) + ": graph is None; pass a Graph or SumoNet");
  return g;
}

// An arc metric read in place from a numpy array's memory.
template <class T>
struct ArrayMetric {
  const T* values;
  T operator()(ArcId a) const noexcept { return values[a.index()]; }
};

// A metric argument: the array it reads (held while a query runs) and how to read it. uint32 and
// float64 arrays in C order are read where they are; other numeric arrays are converted to a
// float64 copy.
struct MetricArg {
  py::array array;
  std::variant<ArrayMetric<std::uint32_t>, ArrayMetric<double>> metric;
};

// `weights` (None: the graph's own) checked against the graph: one value per arc. `what` names
// the argument in messages.
MetricArg metric_arg(const Graph& g, const py::object& weights, const char* what);
// As metric_arg, but always float64 (lengths of the alternatives' similarity).
MetricArg real_metric_arg(const Graph& g, const py::object& values, const char* what);

// An integer argument as Python code gives one: an int, or anything with __index__ (numpy's
// integers); not a bool. `fits` is false for a value beyond 64 bits.
struct PyIndex {
  long long value = 0;
  bool fits = true;
};
inline std::optional<PyIndex> as_index(const py::handle& h) {
  if (py::isinstance<py::bool_>(h) || !PyIndex_Check(h.ptr())) return std::nullopt;
  const py::object number = py::reinterpret_steal<py::object>(PyNumber_Index(h.ptr()));
  if (!number) throw py::error_already_set();
  int overflow = 0;
  const long long value = PyLong_AsLongLongAndOverflow(number.ptr(), &overflow);
  return PyIndex{value, overflow == 0};
}

// A node argument: an int in [0, num_nodes), or for a SumoNet an edge id (str).
NodeId node_arg(const Graph& g, const py::handle& value, const char* what);

// A path as Python sees it: node and arc ids as numpy arrays, its cost (int for integer metrics),
// and for a SumoNet its SUMO edge ids.
struct PyPath {
  py::array_t<std::uint32_t> nodes;
  py::array_t<std::uint32_t> arcs;
  py::object cost;
  py::object edges;  // list[str] or None
};

// A numpy array (1-D) holding a copy of the values.
template <class T>
py::array_t<T> to_numpy(const std::vector<T>& values) {
  py::array_t<T> out(static_cast<py::ssize_t>(values.size()));
  std::copy(values.begin(), values.end(), out.mutable_data());
  return out;
}

// A numpy array (1-D) holding a copy of the ids' values.
template <class Id>
py::array_t<std::uint32_t> id_array(std::span<const Id> ids) {
  py::array_t<std::uint32_t> out(static_cast<py::ssize_t>(ids.size()));
  auto* data = out.mutable_data();
  for (std::size_t i = 0; i < ids.size(); ++i) data[i] = ids[i].value();
  return out;
}

// The SUMO edge ids of a path's nodes, or None for a graph without names.
py::object edge_names(const Graph& g, std::span<const NodeId> nodes);

template <class Dist>
PyPath to_py_path(const Graph& g, const PathView<Dist>& p) {
  return {id_array(p.nodes), id_array(p.arcs), py::cast(p.cost), edge_names(g, p.nodes)};
}

// One query object of a Python class is used by one thread at a time: its scratch is its own and
// the GIL is released while it runs. A second thread gets a RuntimeError, not a data race.
class InUse {
 public:
  explicit InUse(std::mutex& m, const char* who) : lock_(m, std::try_to_lock) {
    if (!lock_.owns_lock()) {
      throw std::runtime_error(std::string(who) +
                               ": this query object is running in another thread; make one "
                               "query object per thread");
    }
  }

 private:
  std::unique_lock<std::mutex> lock_;
};

// A query type's two instantiations, made on first use: integer weights give int64 distances
// (the library's distance_for_t), float64 weights double.
template <class IntegerQuery, class RealQuery>
class ByDistance {
 public:
  template <class Dist>
  auto& get(const StaticDigraph& g) {
    if constexpr (std::is_same_v<Dist, double>) {
      if (!real_) real_.emplace(g);
      return *real_;
    } else {
      if (!integer_) integer_.emplace(g);
      return *integer_;
    }
  }

 private:
  std::optional<IntegerQuery> integer_;
  std::optional<RealQuery> real_;
};

// The module's parts, one function per binding file.
void bind_errors(py::module_& m);
void bind_graph(py::module_& m);
void bind_search(py::module_& m);
void bind_road(py::module_& m);
void bind_traffic(py::module_& m);
void bind_travel_time(py::module_& m);
void bind_sumo(py::module_& m);      // when built with DYNROUTE_PYTHON_SUMO
void bind_decision(py::module_& m);  // (the Python policy's input: with dynroute.sumo)

}  // namespace dynroute::python
