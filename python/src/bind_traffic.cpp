// dynroute.MarkovPredictor: the Markov edge-state estimator (traffic/markov.hpp) with its
// forecasts, fed with observations from Python; on a SumoNet its edges are SUMO edge ids.
#include <pybind11/stl.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "dynroute/road/edge_attributes.hpp"
#include "dynroute/traffic/markov.hpp"
#include "graph.hpp"

namespace dynroute::python {
namespace {

class MarkovPredictor {
 public:
  MarkovPredictor(std::vector<double> free_times,
                  const std::optional<std::vector<std::uint32_t>>& classes,
                  traffic::MarkovOptions o, std::shared_ptr<Graph> net = nullptr)
      : net_(std::move(net)),
        markov_(classes ? traffic::MarkovEdgeStates(std::move(free_times), *classes, std::move(o))
                        : traffic::MarkovEdgeStates(std::move(free_times), std::move(o))) {}

  // An edge argument: a node id (int) in [0, num_edges), or on a SumoNet an edge id.
  NodeId edge(const py::handle& value, const char* what) const {
    if (net_) return node_arg(*net_, value, what);
    const std::optional<PyIndex> i = as_index(value);
    const auto n = static_cast<long long>(markov_.num_edges());
    if (!i || !i->fits || i->value < 0 || i->value >= n) {
      throw InvalidArgument(std::string(what) + ": " + py::repr(value).cast<std::string>() +
                            " is no edge: expected an int in [0, " + std::to_string(n) + ")");
    }
    return NodeId(static_cast<std::uint32_t>(i->value));
  }

  void observe(const py::handle& e, double travel_time, double mean_speed, double vehicles,
               double entered) {
    markov_.observe(edge(e, "MarkovPredictor.observe"),
                    {mean_speed, vehicles, travel_time, entered});
  }

  // One interval for every edge: travel times by node (negative: no vehicle), and optionally the
  // vehicles that entered each.
  void observe_all(const py::object& travel_times, const py::object& entered) {
    const auto times = per_edge(travel_times, "MarkovPredictor.observe_all: travel_times");
    const std::optional<py::array_t<double>> in =
        entered.is_none()
            ? std::nullopt
            : std::optional(per_edge(entered, "MarkovPredictor.observe_all: entered"));
    const double* t = times.data();
    const double* e = in ? in->data() : nullptr;
    py::gil_scoped_release release;
    for (std::uint32_t v = 0; v < markov_.num_edges(); ++v) {
      markov_.observe(NodeId(v), {-1, -1, t[v], e ? e[v] : -1});
    }
  }

  py::array_t<double> state_distribution(const py::handle& e, int h) const {
    const traffic::StateVector p =
        markov_.predict(edge(e, "MarkovPredictor.state_distribution"), h);
    py::array_t<double> out(p.size());
    for (Eigen::Index i = 0; i < p.size(); ++i) out.mutable_data()[i] = p(i);
    return out;
  }

  py::array_t<double> transition_matrix(const py::handle& e) const {
    const traffic::StateMatrix m =
        markov_.transition_matrix(edge(e, "MarkovPredictor.transition_matrix"));
    py::array_t<double> out({m.rows(), m.cols()});
    auto view = out.mutable_unchecked<2>();
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      for (Eigen::Index j = 0; j < m.cols(); ++j) view(i, j) = m(i, j);
    }
    return out;
  }

  std::pair<double, double> predict_path(const std::vector<py::object>& edges,
                                         const std::optional<std::vector<double>>& delays,
                                         double start) const {
    std::vector<NodeId> ids;
    for (const py::object& e : edges) ids.push_back(edge(e, "MarkovPredictor.predict_path"));
    const std::vector<double> d = delays.value_or(std::vector<double>(ids.size(), 0.0));
    const traffic::EdgePrediction p = markov_.predict_path(ids, d, start);
    return {p.mean, p.variance};
  }

  int state(const py::handle& e) const { return markov_.state(edge(e, "MarkovPredictor.state")); }
  std::pair<double, double> expected_time(const py::handle& e, int h) const {
    const traffic::EdgePrediction r =
        markov_.expected_time(edge(e, "MarkovPredictor.expected_time"), h);
    return {r.mean, r.variance};
  }
  traffic::EdgeForecast forecast(const py::handle& e, int h) const {
    return markov_.forecast(edge(e, "MarkovPredictor.forecast"), h);
  }
  const traffic::MarkovEdgeStates& markov() const { return markov_; }

 private:
  py::array_t<double> per_edge(const py::object& values, const char* what) const {
    auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(values);
    if (!a || a.ndim() != 1 || static_cast<std::size_t>(a.size()) != markov_.num_edges()) {
      throw InvalidArgument(std::string(what) + ": expected one number per edge (" +
                            std::to_string(markov_.num_edges()) + ")");
    }
    return a;
  }

  std::shared_ptr<Graph> net_;
  traffic::MarkovEdgeStates markov_;
};

traffic::MarkovOptions options(std::vector<double> thresholds, double alpha, double beta,
                               double interval, double min_edge_samples, double calibration_rate,
                               double point_window) {
  traffic::MarkovOptions o;
  o.thresholds = std::move(thresholds);
  o.alpha = alpha;
  o.beta = beta;
  o.interval = interval;
  o.min_edge_samples = min_edge_samples;
  o.calibration_rate = calibration_rate;
  o.point_window = point_window;
  return o;
}

// The predictor for a SumoNet's edges: free-flow times and classes from the net.
std::unique_ptr<MarkovPredictor> for_net(std::shared_ptr<Graph> net, traffic::MarkovOptions o) {
  if (!net || net->road() == nullptr) {
    throw InvalidArgument("MarkovPredictor.for_net: expected a SumoNet");
  }
  const Road& r = *net->road();
  return std::make_unique<MarkovPredictor>(road::edge_free_flow_times(r.net, r.turns),
                                           road::edge_classes(r.net, r.turns), std::move(o), net);
}

void bind_forecast(py::module_& m) {
  py::class_<traffic::EdgeForecast>(m, "EdgeForecast", R"doc(
One edge's predicted travel time h intervals ahead, summarised: `point` (the centre of the
densest window of the law), `median`, and the 80 % interval `lower` (10 %) to `upper` (90 %), in
seconds.

>>> f = dynroute.MarkovPredictor([10.0, 20.0]).forecast(0, 1)
>>> f.lower <= f.median <= f.upper
True
)doc")
      .def_readonly("point", &traffic::EdgeForecast::point, "s, the point forecast.")
      .def_readonly("median", &traffic::EdgeForecast::median, "s.")
      .def_readonly("lower", &traffic::EdgeForecast::lower, "s, the 10 % quantile.")
      .def_readonly("upper", &traffic::EdgeForecast::upper, "s, the 90 % quantile.");
}

// The class: its construction (from free-flow times, or a SumoNet).
py::class_<MarkovPredictor> bind_predictor(py::module_& m) {
  return py::class_<MarkovPredictor>(m, "MarkovPredictor", R"doc(
The Markov chain over each edge's congestion state (free, slowed, congested, jammed: the log ratio
of travel time to free flow cut at 0.2, 0.7 and 1.6), learnt online from one observation per
edge and interval, and the predictive law of each edge's travel time h intervals ahead
(include/dynroute/traffic/markov.hpp has the model; docs/prediction.md measures it).

MarkovPredictor(free_times, edge_classes=None, *, thresholds, alpha, beta, interval, ...): edges
0 .. len(free_times) - 1. MarkovPredictor.for_net(net) takes a SumoNet's edges (free-flow times
and classes from the net) and accepts SUMO edge ids.

>>> mp = dynroute.MarkovPredictor([10.0, 20.0])
>>> for _ in range(6):
...     mp.observe(0, travel_time=40.0, entered=1)   # 4 x free flow: congested
>>> mp.state(0), mp.state(1)
(2, -1)
>>> round(mp.expected_time(0, 1)[0]) > 10
True
)doc")
      .def(py::init([](std::vector<double> free_times,
                       std::optional<std::vector<std::uint32_t>> classes,
                       std::vector<double> thresholds, double alpha, double beta, double interval,
                       double min_samples, double calibration, double window) {
             return std::make_unique<MarkovPredictor>(
                 std::move(free_times), classes,
                 options(std::move(thresholds), alpha, beta, interval, min_samples, calibration,
                         window));
           }),
           py::arg("free_times"), py::arg("edge_classes") = py::none(), py::kw_only(),
           py::arg("thresholds") = std::vector<double>{0.2, 0.7, 1.6}, py::arg("alpha") = 0.5,
           py::arg("beta") = 3.0, py::arg("interval") = 30.0, py::arg("min_edge_samples") = 3.0,
           py::arg("calibration_rate") = 0.01, py::arg("point_window") = 0.15)
      .def_static(
          "for_net",
          [](std::shared_ptr<Graph> net, std::vector<double> thresholds, double interval) {
            traffic::MarkovOptions o;
            o.thresholds = std::move(thresholds);
            o.interval = interval;
            return for_net(std::move(net), std::move(o));
          },
          py::arg("net"), py::kw_only(), py::arg("thresholds") = std::vector<double>{0.2, 0.7, 1.6},
          py::arg("interval") = 30.0,
          "The predictor of a SumoNet's edges (node ids or SUMO edge ids).");
}

}  // namespace

void bind_traffic(py::module_& m) {
  bind_forecast(m);
  bind_predictor(m)
      .def("observe", &MarkovPredictor::observe, py::arg("edge"), py::kw_only(),
           py::arg("travel_time") = -1.0, py::arg("mean_speed") = -1.0, py::arg("vehicles") = -1.0,
           py::arg("entered") = -1.0,
           "One interval's observation of an edge (negative: not known; no travel time: free "
           "flow).")
      .def("observe_all", &MarkovPredictor::observe_all, py::arg("travel_times"),
           py::arg("entered") = py::none(),
           "One interval for every edge: travel times by edge (negative: no vehicle), and the "
           "vehicles that entered each (optional).")
      .def("state", &MarkovPredictor::state, py::arg("edge"),
           "The edge's current state (0 free .. K - 1), -1 if never observed.")
      .def("state_distribution", &MarkovPredictor::state_distribution, py::arg("edge"),
           py::arg("h"), "The state's distribution h intervals ahead (a K-vector).")
      .def("transition_matrix", &MarkovPredictor::transition_matrix, py::arg("edge"),
           "The edge's K x K transition matrix (shrunk toward its class's).")
      .def("expected_time", &MarkovPredictor::expected_time, py::arg("edge"), py::arg("h"),
           "(mean s, variance s^2) of the edge's travel time h intervals ahead.")
      .def("forecast", &MarkovPredictor::forecast, py::arg("edge"), py::arg("h"),
           "The EdgeForecast h intervals ahead.")
      .def("predict_path", &MarkovPredictor::predict_path, py::arg("edges"),
           py::arg("delays") = py::none(), py::arg("start") = 0.0,
           "(mean s, variance s^2) of a route's time, each edge at the interval the vehicle "
           "reaches it; delays[i] is the junction time before edge i.")
      .def_property_readonly(
          "num_edges", [](const MarkovPredictor& p) { return p.markov().num_edges(); },
          "Number of edges.")
      .def_property_readonly(
          "num_states", [](const MarkovPredictor& p) { return p.markov().num_states(); },
          "K, the number of congestion states.");
}

}  // namespace dynroute::python
