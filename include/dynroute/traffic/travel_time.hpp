// Real-time turn travel times: t(e -> f) = junction time + l(f) / v_avg(f) + signal_wait(e -> f)
// + turn_queue(e -> f).
//
// Contract
//   TravelTimeModel is a metric (ArcWeights) over a turn graph. Per edge it keeps a smoothed
//   average speed (or a smoothed measured travel time, when the simulator gives one) from
//   observations, exponentially as SUMO's rerouting device does: value = w * old + (1 - w) * new
//   with w = adaptation_weight. An edge never observed, or observed empty (no vehicles, no speed),
//   falls back to free flow (its speed limit). Speeds are clamped below at min_speed so a standing
//   queue gives a large finite time, never infinity.
//   Signal wait per turn: for a signalised link of cycle C and green g, red r = C - g, a uniformly
//   arriving vehicle waits r^2 / (2C) on average (the expected red wait). A live value, when the
//   simulator knows the current phase, replaces it with set_live_signal_wait().
//   Turn queue per turn e -> f: where e's lanes are turn-specific, the seconds a vehicle bound
//   for f waits on e beyond e's average (a queue for one turn that the edge's mean hides),
//   smoothed like the edge times from observe_turn(); a negative excess counts as 0 (a vehicle
//   cannot count on the faster lane), and so does an unknown one. Where no turn is observed it
//   stays 0.
//   Checked (InvalidArgument): adaptation_weight in [0, 1), min_speed > 0, node and arc ids, and
//   observation values (finite, >= 0, or negative meaning "unknown"; turn excesses finite).
//   Complexity: O(1) per observation and per metric evaluation.
#pragma once

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "dynroute/core/error.hpp"
#include "dynroute/core/format.hpp"
#include "dynroute/road/road_network.hpp"
#include "dynroute/road/turn_graph.hpp"
#include "dynroute/traffic/observation.hpp"

namespace dynroute::traffic {

// Expected wait at a fixed-time signal for a uniformly arriving vehicle: r^2 / (2C), r = C - g.
inline double expected_red_wait(double cycle, double green) {
  if (!(cycle > 0) || !(green >= 0) || green > cycle + 1e-9) {
    throw InvalidArgument("expected_red_wait: cycle " + std::to_string(cycle) + " and green " +
                          std::to_string(green) + " need cycle > 0 and 0 <= green <= cycle");
  }
  const double red = std::max(0.0, cycle - green);
  return red * red / (2.0 * cycle);
}

// The static expected signal wait of each turn (0 where the turn is not signalised).
inline ArcArray<double> signal_waits(const road::RoadNetwork& net, const road::TurnGraph& tg) {
  ArcArray<double> wait(tg.graph.num_arcs(), 0.0);
  for (std::uint32_t i = 0; i < tg.graph.num_arcs(); ++i) {
    const road::Connection& c = net.connections[tg.connection[ArcId(i)]];
    if (!c.traffic_light.valid()) continue;
    const road::TrafficLight& tl = net.traffic_lights[c.traffic_light];
    wait[ArcId(i)] = expected_red_wait(tl.cycle, tl.green[static_cast<std::size_t>(c.link_index)]);
  }
  return wait;
}

struct TravelTimeOptions {
  double adaptation_weight = 0.5;  // weight of the old value in the exponential smoothing
  double min_speed = 0.1;          // m/s
};

class TravelTimeModel {
 public:
  TravelTimeModel(const road::RoadNetwork& net, const road::TurnGraph& tg,
                  TravelTimeOptions options = {});

  // Folds one observation of the edge that is turn-graph node v into its smoothed state.
  void observe(NodeId v, const EdgeObservation& obs);
  // Folds one interval's excess (s) of the turn's lanes over its from-edge's average into the
  // turn's smoothed queue; nothing known counts as no excess.
  void observe_turn(ArcId a, std::optional<double> excess);
  // Forgets every observation (free flow everywhere again).
  void reset();

  // The metric: seconds for the turn a (junction, then the next edge, plus the signal wait and
  // the turn's queue).
  double operator()(ArcId a) const noexcept {
    return junction_time_[a] + edge_time(tg_->graph.head(a)) + signal_wait(a) + turn_queue_[a];
  }
  // Seconds to drive the edge of node v at its current smoothed speed.
  double edge_time(NodeId v) const noexcept { return edge_time_[v]; }
  double free_flow_edge_time(NodeId v) const noexcept { return length_[v] / speed_limit_[v]; }
  double length(NodeId v) const noexcept { return length_[v]; }
  double signal_wait(ArcId a) const noexcept {
    return live_wait_[a] >= 0 ? live_wait_[a] : static_wait_[a];
  }
  double static_signal_wait(ArcId a) const noexcept { return static_wait_[a]; }
  bool signalised(ArcId a) const noexcept { return signalised_[a] != 0; }
  // Seconds a vehicle waits on the turn's from-edge beyond that edge's mean (see the contract).
  double turn_queue(ArcId a) const noexcept { return turn_queue_[a]; }
  // Replaces the turn's expected red wait by a live value (seconds); a negative value clears it.
  void set_live_signal_wait(ArcId a, double seconds);
  bool observed(NodeId v) const noexcept { return observed_[v] != 0; }

  const road::TurnGraph& turn_graph() const noexcept { return *tg_; }

 private:
  const road::TurnGraph* tg_;
  TravelTimeOptions o_;
  NodeArray<double> length_, speed_limit_, edge_time_;
  NodeArray<std::uint8_t> observed_;
  ArcArray<double> junction_time_, static_wait_, live_wait_, turn_queue_;
  ArcArray<std::uint8_t> turn_observed_;
  ArcArray<std::uint8_t> signalised_;
};

// ---------------------------------------------------------------------------------------------
// Implementation

inline TravelTimeModel::TravelTimeModel(const road::RoadNetwork& net, const road::TurnGraph& tg,
                                        TravelTimeOptions options)
    : tg_(&tg), o_(options) {
  if (!(o_.adaptation_weight >= 0.0 && o_.adaptation_weight < 1.0)) {
    throw InvalidArgument("TravelTimeModel: adaptation_weight " +
                          std::to_string(o_.adaptation_weight) + " is outside [0, 1)");
  }
  if (!(o_.min_speed > 0.0)) {
    throw InvalidArgument("TravelTimeModel: min_speed " + std::to_string(o_.min_speed) +
                          " must be > 0");
  }
  const std::size_t n = tg.graph.num_nodes(), m = tg.graph.num_arcs();
  length_.resize(n);
  speed_limit_.resize(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    const road::EdgeId e = tg.edge[NodeId(i)];
    length_[NodeId(i)] = net.edge_length(e);
    speed_limit_[NodeId(i)] = net.edge_speed(e, tg.classes);
  }
  junction_time_.resize(m);
  live_wait_.assign(m, -1.0);
  signalised_.assign(m, 0);
  static_wait_ = signal_waits(net, tg);
  for (std::uint32_t i = 0; i < m; ++i) {
    const road::Connection& c = net.connections[tg.connection[ArcId(i)]];
    junction_time_[ArcId(i)] = c.via_time;
    signalised_[ArcId(i)] = c.traffic_light.valid() ? 1 : 0;
  }
  reset();
}

inline void TravelTimeModel::reset() {
  edge_time_.resize(length_.size());
  observed_.assign(length_.size(), 0);
  turn_queue_.assign(junction_time_.size(), 0.0);
  turn_observed_.assign(junction_time_.size(), 0);
  for (std::uint32_t i = 0; i < length_.size(); ++i) {
    edge_time_[NodeId(i)] = free_flow_edge_time(NodeId(i));
  }
}

inline void TravelTimeModel::observe(NodeId v, const EdgeObservation& obs) {
  if (!v.valid() || v.index() >= length_.size()) {
    throw InvalidArgument("TravelTimeModel::observe: node " + to_string(v) +
                          " is out of range: the turn graph has " + std::to_string(length_.size()) +
                          " nodes");
  }
  check_observation(obs, "TravelTimeModel::observe", v);
  double now = -1;
  if (obs.travel_time > 0) {
    now = obs.travel_time;
  } else if (obs.mean_speed >= 0 && obs.vehicles != 0) {
    now = length_[v] / std::max(o_.min_speed, std::min(obs.mean_speed, speed_limit_[v]));
  }
  if (now < 0) now = free_flow_edge_time(v);  // empty edge: free flow
  const double w = observed_[v] ? o_.adaptation_weight : 0.0;
  edge_time_[v] = w * edge_time_[v] + (1.0 - w) * now;
  observed_[v] = 1;
}

inline void TravelTimeModel::observe_turn(ArcId a, std::optional<double> excess) {
  if (!a.valid() || a.index() >= turn_queue_.size()) {
    throw InvalidArgument("TravelTimeModel::observe_turn: arc " + to_string(a) +
                          " is out of range: the turn graph has " +
                          std::to_string(turn_queue_.size()) + " arcs");
  }
  if (excess && !std::isfinite(*excess)) {
    throw InvalidArgument("TravelTimeModel::observe_turn: arc " + to_string(a) + ": excess " +
                          dynroute::detail::number_to_string(*excess) + " is not finite");
  }
  const double now = std::max(0.0, excess.value_or(0.0));
  const double w = turn_observed_[a] ? o_.adaptation_weight : 0.0;
  turn_queue_[a] = w * turn_queue_[a] + (1.0 - w) * now;
  turn_observed_[a] = 1;
}

inline void TravelTimeModel::set_live_signal_wait(ArcId a, double seconds) {
  if (!a.valid() || a.index() >= live_wait_.size()) {
    throw InvalidArgument("TravelTimeModel::set_live_signal_wait: arc " + to_string(a) +
                          " is out of range");
  }
  if (!std::isfinite(seconds)) {
    throw InvalidArgument("TravelTimeModel::set_live_signal_wait: arc " + to_string(a) + ": wait " +
                          std::to_string(seconds) + " is not finite");
  }
  live_wait_[a] = seconds;
}

}  // namespace dynroute::traffic
