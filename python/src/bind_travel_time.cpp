// dynroute.TravelTimes: the real-time turn travel-time model (traffic/travel_time.hpp) of a
// SumoNet, fed with observations from Python, as a metric the query objects take (weights()).
#include <pybind11/stl.h>

#include <memory>
#include <optional>
#include <string>

#include "dynroute/traffic/travel_time.hpp"
#include "graph.hpp"

namespace dynroute::python {
namespace {

class TravelTimes {
 public:
  TravelTimes(std::shared_ptr<Graph> net, double adaptation_weight, double min_speed)
      : net_(sumo_net(std::move(net))),
        model_(net_->road()->net, net_->road()->turns, {adaptation_weight, min_speed}) {}

  NodeId edge(const py::handle& value, const char* what) const {
    return node_arg(*net_, value, what);
  }
  // The turn between two edges (SUMO ids or node ids); InvalidArgument where SUMO has none.
  ArcId turn(const py::handle& from, const py::handle& to, const char* what) const {
    const road::TurnGraph& tg = net_->road()->turns;
    const NodeId f = edge(from, what), t = edge(to, what);
    const ArcId a = tg.turn(f, t);
    if (!a.valid()) {
      throw InvalidArgument(std::string(what) + ": no turn from edge '" +
                            tg.sumo_id(net_->road()->net, f) + "' to '" +
                            tg.sumo_id(net_->road()->net, t) + "'");
    }
    return a;
  }

  void observe(const py::handle& e, double mean_speed, double vehicles, double travel_time,
               double entered) {
    model_.observe(edge(e, "TravelTimes.observe"), {mean_speed, vehicles, travel_time, entered});
  }
  // Every turn's current time, by arc id: the metric for ShortestPaths and the others.
  py::array_t<double> weights() const {
    py::array_t<double> out(static_cast<py::ssize_t>(net_->digraph().num_arcs()));
    double* data = out.mutable_data();
    for (std::uint32_t a = 0; a < net_->digraph().num_arcs(); ++a) data[a] = model_(ArcId(a));
    return out;
  }
  traffic::TravelTimeModel& model() { return model_; }
  const traffic::TravelTimeModel& model() const { return model_; }

 private:
  static std::shared_ptr<const Graph> sumo_net(std::shared_ptr<Graph> net) {
    if (!net) throw InvalidArgument("TravelTimes: net is None; pass a SumoNet");
    if (!net->road()) {
      throw InvalidArgument(
          "TravelTimes: the graph is no SumoNet (read one with dynroute.read_sumo_net)");
    }
    return net;
  }

  std::shared_ptr<const Graph> net_;  // kept alive: the model points into its net
  traffic::TravelTimeModel model_;
};

// A member of the model about one turn, given by its two edges.
template <class Result>
auto per_turn(Result (traffic::TravelTimeModel::*member)(ArcId) const noexcept, const char* what) {
  return [member, what](const TravelTimes& t, const py::handle& from, const py::handle& to) {
    return (t.model().*member)(t.turn(from, to, what));
  };
}

// A member of the model about one edge.
template <class Result>
auto per_edge(Result (traffic::TravelTimeModel::*member)(NodeId) const noexcept, const char* what) {
  return [member, what](const TravelTimes& t, const py::handle& e) {
    return (t.model().*member)(t.edge(e, what));
  };
}

constexpr const char* kDoc = R"doc(
The real-time travel time of each turn of a SumoNet, the paper's t(e) = l(e) / v_avg(e) + signal
wait: the junction's own time, then the next edge at its smoothed mean speed (free flow until
observed), plus the turn's signal wait (the expected red wait r^2 / 2C of its fixed-time plan, or
a live value) and its turn queue (include/dynroute/traffic/travel_time.hpp has the contract).
weights() gives every turn's time by arc id, the metric the query objects take.

TravelTimes(net, *, adaptation_weight=0.5, min_speed=0.1): the smoothing is
new = adaptation_weight * old + (1 - adaptation_weight) * observed, as SUMO's rerouting device.

>>> net = dynroute.read_sumo_net('tiny.net.xml')
>>> times = dynroute.TravelTimes(net)
>>> times.edge_time('E1') == times.free_flow_edge_time('E1')
True
>>> times.observe('E1', mean_speed=2.0)
>>> round(times.edge_time('E1'), 3) == round(times.length('E1') / 2.0, 3)   # first observation
True
>>> times.time('E0', 'E1') >= times.edge_time('E1')
True
)doc";

// What feeds the model: observations, live signal waits, reset.
void bind_inputs(py::class_<TravelTimes>& c) {
  c.def(py::init<std::shared_ptr<Graph>, double, double>(), py::arg("net"), py::kw_only(),
        py::arg("adaptation_weight") = 0.5, py::arg("min_speed") = 0.1)
      .def("observe", &TravelTimes::observe, py::arg("edge"), py::kw_only(),
           py::arg("mean_speed") = -1.0, py::arg("vehicles") = -1.0, py::arg("travel_time") = -1.0,
           py::arg("entered") = -1.0,
           "One interval's observation of an edge (negative: not known; a travel time wins over a "
           "speed; no vehicles and no speed: free flow).")
      .def(
          "observe_turn",
          [](TravelTimes& t, const py::handle& from, const py::handle& to,
             std::optional<double> excess) {
            t.model().observe_turn(t.turn(from, to, "TravelTimes.observe_turn"), excess);
          },
          py::arg("from_edge"), py::arg("to_edge"), py::arg("excess"),
          "One interval's seconds that vehicles bound for this turn wait on from_edge beyond its "
          "average (None: not known).")
      .def(
          "set_live_signal_wait",
          [](TravelTimes& t, const py::handle& from, const py::handle& to, double seconds) {
            t.model().set_live_signal_wait(t.turn(from, to, "TravelTimes.set_live_signal_wait"),
                                           seconds);
          },
          py::arg("from_edge"), py::arg("to_edge"), py::arg("seconds"),
          "The turn's wait at its signal now (e.g. until its next green); negative: back to the "
          "plan's expected red wait.")
      .def(
          "reset", [](TravelTimes& t) { t.model().reset(); }, "Forgets every observation.");
}

// What the model says: per turn, per edge, and every turn's time as a metric.
void bind_outputs(py::class_<TravelTimes>& c) {
  c.def(
       "time",
       [](const TravelTimes& t, const py::handle& from, const py::handle& to) {
         return t.model()(t.turn(from, to, "TravelTimes.time"));
       },
       py::arg("from_edge"), py::arg("to_edge"),
       "Seconds for the turn: junction, the next edge, signal wait, turn queue.")
      .def("signal_wait",
           per_turn(&traffic::TravelTimeModel::signal_wait, "TravelTimes.signal_wait"),
           py::arg("from_edge"), py::arg("to_edge"),
           "Seconds of the turn's signal wait (the live value where set, else the plan's).")
      .def(
          "static_signal_wait",
          per_turn(&traffic::TravelTimeModel::static_signal_wait, "TravelTimes.static_signal_wait"),
          py::arg("from_edge"), py::arg("to_edge"),
          "The plan's expected red wait r^2 / 2C for the turn (0 where it has no signal).")
      .def("turn_queue", per_turn(&traffic::TravelTimeModel::turn_queue, "TravelTimes.turn_queue"),
           py::arg("from_edge"), py::arg("to_edge"), "Seconds of the turn's smoothed queue.")
      .def("signalised", per_turn(&traffic::TravelTimeModel::signalised, "TravelTimes.signalised"),
           py::arg("from_edge"), py::arg("to_edge"), "Whether a traffic light controls the turn.")
      .def("edge_time", per_edge(&traffic::TravelTimeModel::edge_time, "TravelTimes.edge_time"),
           py::arg("edge"), "Seconds to drive the edge at its smoothed speed.")
      .def("free_flow_edge_time",
           per_edge(&traffic::TravelTimeModel::free_flow_edge_time,
                    "TravelTimes.free_flow_edge_time"),
           py::arg("edge"), "Seconds to drive the edge at its speed limit.")
      .def("length", per_edge(&traffic::TravelTimeModel::length, "TravelTimes.length"),
           py::arg("edge"), "The edge's length, m.")
      .def("observed", per_edge(&traffic::TravelTimeModel::observed, "TravelTimes.observed"),
           py::arg("edge"),
           "Whether an observation reached the edge (the next one is smoothed with it).")
      .def("weights", &TravelTimes::weights,
           "Every turn's time now, by arc id (a float64 array: the metric for ShortestPaths, "
           "KShortestPaths and Alternatives).");
}

}  // namespace

void bind_travel_time(py::module_& m) {
  py::class_<TravelTimes> c(m, "TravelTimes", kDoc);
  bind_inputs(c);
  bind_outputs(c);
  m.def("expected_red_wait", &traffic::expected_red_wait, py::arg("cycle"), py::arg("green"),
        R"doc(
The mean wait at a fixed-time signal of a vehicle arriving at a uniform time: r^2 / (2 C), with
C the cycle and r = C - green the red time.

>>> dynroute.expected_red_wait(60.0, 30.0)
7.5
)doc");
}

}  // namespace dynroute::python
