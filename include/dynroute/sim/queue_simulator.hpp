// QueueSimulator: a small mesoscopic traffic simulator on a SUMO net, deterministic and fast, that
// satisfies navigate::TrafficSimulator: the reference simulator to embed the navigator in and test
// it against (SUMO itself stays in examples/sumo). Needs pugixml (dynroute::sumo) for its demand.
//
// Model (one step = 1 s):
//   Each edge (turn-graph node) is one FIFO queue. A vehicle that enters an edge at time t may
//   leave it from t + (the turn's via time) + length / speed limit on, once it is at the head of
//   the queue, the edge's outflow allows it (lanes vehicles per 2 s saturation headway), the turn's
//   signal passes (the net's first program, run as a fixed-time plan) and the next edge has room
//   (lanes x length / 7.5 m vehicles, at least one). A head that has waited teleport_after seconds
//   moves on regardless of room and signal, counted as a teleport (as SUMO does), so the network
//   never locks up. A vehicle on its last edge arrives when it may leave.
//   The clock starts at the first departure. Departures: from its depart time a vehicle waits for
//   room on its first edge (its insertion delay). A trip is routed at insertion by free-flow
//   Dijkstra through its via edges. Vehicles whose route the turn graph cannot drive (other vehicle
//   classes, missing turns) are not inserted and are listed in rejected(). Observations: every
//   observation_period seconds each edge closes an interval (mean time of the vehicles that left
//   it, vehicles that entered, vehicles on it at the close); observe() reports the latest closed
//   one. Checked (InvalidArgument): observation_period > 0, teleport_after > 0; set_route's route
//   (returns false, nothing changed, unless the vehicle is driving, the route starts at its edge
//   and every step is a turn of the graph).
#pragma once

#include <algorithm>
#include <cmath>
#include <deque>
#include <optional>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

#include "dynroute/io/sumo_routes.hpp"
#include "dynroute/navigate/simulator.hpp"
#include "dynroute/road/turn_graph.hpp"
#include "dynroute/search/dijkstra.hpp"
#include "dynroute/traffic/travel_time.hpp"

namespace dynroute::sim {

struct QueueOptions {
  double observation_period = 30;  // s
  double teleport_after = 300;     // s at the head of a queue
};

// What happened to one vehicle, for the results table.
struct TripRecord {
  std::string id;
  double depart = 0;          // s, planned
  double inserted = -1;       // s; -1: never inserted
  double arrived = -1;        // s; -1: still driving
  double route_length = 0;    // m, of the edges entered
  double free_flow_time = 0;  // s, of the edges entered and their turns
  int reroutes = 0;
  int teleports = 0;
};

class QueueSimulator {
 public:
  QueueSimulator(const road::RoadNetwork& net, const road::TurnGraph& tg,
                 const std::vector<io::Demand>& demand, QueueOptions options = {});

  // Advances one step (1 s).
  void step();
  bool finished() const noexcept { return running_ == 0 && next_pending_ == pending_.size(); }

  // navigate::TrafficSimulator
  double time() const noexcept { return now_; }
  double step_length() const noexcept { return 1.0; }
  const std::vector<std::string>& departed() const noexcept { return departed_; }
  const std::vector<std::string>& arrived() const noexcept { return arrived_; }
  const std::vector<std::string>& vanished() const noexcept { return vanished_; }
  std::optional<navigate::VehiclePosition> position(const std::string& vehicle) const;
  traffic::EdgeObservation observe(NodeId edge) const { return closed_[edge.index()]; }
  std::optional<double> signal_wait(ArcId turn) const;
  bool set_route(const std::string& vehicle, std::span<const NodeId> route);

  const std::vector<TripRecord>& trips() const noexcept { return records_; }
  const std::vector<std::string>& rejected() const noexcept { return rejected_; }
  std::size_t running() const noexcept { return running_; }

 private:
  struct Vehicle {
    std::vector<NodeId> route;
    std::size_t index = 0;   // of the current edge in route
    double ready = 0;        // s: may leave the current edge from then on
    double entered = 0;      // s: entered the current edge
    double head_since = -1;  // s: at the head of its queue since (-1: not at the head)
    bool driving = false;
  };
  struct Edge {
    std::deque<std::uint32_t> queue;
    double length = 0, free_time = 0, outflow = 0, budget = 0;
    std::size_t room = 1;
    // The open observation interval.
    double time_sum = 0, left = 0, entered = 0;
  };

  std::optional<std::vector<NodeId>> route_of(const io::Demand& d);
  void insert_departures();
  void move_edge(NodeId e);
  bool may_leave(std::uint32_t v, NodeId e, ArcId a) const;
  void enter(std::uint32_t v, NodeId e, double via_time);
  void arrive(std::uint32_t v, NodeId e);
  void close_interval();

  const road::RoadNetwork* net_;
  const road::TurnGraph* tg_;
  QueueOptions o_;
  traffic::TravelTimeModel free_flow_;
  double now_ = 0;
  std::vector<Edge> edges_;
  std::vector<Vehicle> vehicles_;
  std::vector<TripRecord> records_;
  std::unordered_map<std::string, std::uint32_t> by_name_;
  std::vector<std::uint32_t> pending_;  // by depart, then file order
  std::size_t next_pending_ = 0;
  std::deque<std::uint32_t> waiting_;  // departed, waiting for room on their first edge
  std::size_t running_ = 0;
  std::vector<traffic::EdgeObservation> closed_;
  std::vector<std::string> departed_, arrived_, vanished_, rejected_;
};

// ---------------------------------------------------------------------------------------------
// Implementation

inline QueueSimulator::QueueSimulator(const road::RoadNetwork& net, const road::TurnGraph& tg,
                                      const std::vector<io::Demand>& demand, QueueOptions options)
    : net_(&net), tg_(&tg), o_(options), free_flow_(net, tg) {
  if (!(o_.observation_period > 0) || !(o_.teleport_after > 0)) {
    throw InvalidArgument("QueueSimulator: observation_period and teleport_after must be > 0");
  }
  edges_.resize(tg.graph.num_nodes());
  for (std::uint32_t v = 0; v < edges_.size(); ++v) {
    const road::EdgeId e = tg.edge[NodeId(v)];
    const double lanes = static_cast<double>(std::max<std::uint32_t>(1, net.edges[e].lane_count));
    Edge& edge = edges_[v];
    edge.length = net.edge_length(e);
    edge.free_time = free_flow_.free_flow_edge_time(NodeId(v));
    edge.outflow = lanes / 2.0;  // vehicles per second: one per lane every 2 s
    edge.budget = lanes;
    edge.room = std::max<std::size_t>(1, static_cast<std::size_t>(lanes * edge.length / 7.5));
  }
  closed_.assign(edges_.size(), traffic::EdgeObservation{});
  for (const io::Demand& d : demand) {
    auto route = route_of(d);
    if (!route) {
      rejected_.push_back(d.id);
      continue;
    }
    const auto index = static_cast<std::uint32_t>(vehicles_.size());
    by_name_.emplace(d.id, index);
    vehicles_.push_back({std::move(*route)});
    records_.push_back({d.id, d.depart});
    pending_.push_back(index);
  }
  // The clock starts at the first departure (the demand is in departure order).
  if (!pending_.empty()) now_ = std::floor(records_[pending_.front()].depart);
}

inline std::optional<std::vector<NodeId>> QueueSimulator::route_of(const io::Demand& d) {
  std::vector<NodeId> route;
  if (!d.is_trip()) {
    for (road::EdgeId e : d.route) route.push_back(tg_->node[e]);
  } else {  // free-flow shortest path through the via edges
    if (!d.from.valid() || !d.to.valid()) return std::nullopt;  // from or to inside a junction
    std::vector<NodeId> stops = {tg_->node[d.from]};
    for (road::EdgeId e : d.via) stops.push_back(tg_->node[e]);
    stops.push_back(tg_->node[d.to]);
    Dijkstra<StaticDigraph, double> search(tg_->graph);
    route.push_back(stops.front());
    for (std::size_t i = 0; i + 1 < stops.size(); ++i) {
      if (!stops[i].valid() || !stops[i + 1].valid()) return std::nullopt;
      const auto leg = search.shortest_path(free_flow_, stops[i], stops[i + 1]);
      if (!leg) return std::nullopt;
      route.insert(route.end(), leg->nodes.begin() + 1, leg->nodes.end());
    }
  }
  for (std::size_t i = 0; i < route.size(); ++i) {
    if (!route[i].valid()) return std::nullopt;
    if (i > 0 && !tg_->turn(route[i - 1], route[i]).valid()) return std::nullopt;
  }
  return route;
}

inline void QueueSimulator::step() {
  departed_.clear();
  arrived_.clear();
  vanished_.clear();
  for (Edge& e : edges_) e.budget = std::min(e.budget + e.outflow, 2 * e.outflow);
  for (std::uint32_t v = 0; v < edges_.size(); ++v) move_edge(NodeId(v));
  insert_departures();
  now_ += 1.0;
  const double period = o_.observation_period;
  if (std::floor(now_ / period) > std::floor((now_ - 1.0) / period)) close_interval();
}

inline void QueueSimulator::insert_departures() {
  while (next_pending_ < pending_.size() && records_[pending_[next_pending_]].depart <= now_) {
    waiting_.push_back(pending_[next_pending_++]);
  }
  for (std::size_t n = waiting_.size(); n > 0; --n) {
    const std::uint32_t v = waiting_.front();
    waiting_.pop_front();
    const NodeId first = vehicles_[v].route.front();
    if (edges_[first.index()].queue.size() >= edges_[first.index()].room) {
      waiting_.push_back(v);  // no room yet: keep its turn
      continue;
    }
    records_[v].inserted = now_;
    vehicles_[v].driving = true;
    ++running_;
    departed_.push_back(records_[v].id);
    enter(v, first, 0.0);
  }
}

inline bool QueueSimulator::may_leave(std::uint32_t v, NodeId e, ArcId a) const {
  const Vehicle& veh = vehicles_[v];
  if (now_ - veh.head_since >= o_.teleport_after) return true;  // teleport
  if (edges_[e.index()].budget < 1) return false;
  const road::Connection& c = net_->connections[tg_->connection[a]];
  if (c.traffic_light.valid() && !net_->traffic_lights[c.traffic_light].green_at(
                                     static_cast<std::size_t>(c.link_index), now_)) {
    return false;
  }
  const NodeId next = tg_->graph.head(a);
  return edges_[next.index()].queue.size() < edges_[next.index()].room;
}

inline void QueueSimulator::move_edge(NodeId e) {
  Edge& edge = edges_[e.index()];
  while (!edge.queue.empty()) {
    const std::uint32_t v = edge.queue.front();
    Vehicle& veh = vehicles_[v];
    if (now_ < veh.ready) break;
    if (veh.head_since < 0) veh.head_since = now_;
    if (veh.index + 1 == veh.route.size()) {
      arrive(v, e);
      continue;
    }
    const ArcId a = tg_->turn(e, veh.route[veh.index + 1]);
    if (!may_leave(v, e, a)) break;
    const bool teleport = now_ - veh.head_since >= o_.teleport_after;
    records_[v].teleports += teleport ? 1 : 0;
    edge.queue.pop_front();
    edge.budget -= 1;
    edge.time_sum += now_ - veh.entered;
    edge.left += 1;
    ++veh.index;
    enter(v, veh.route[veh.index], net_->connections[tg_->connection[a]].via_time);
  }
}

inline void QueueSimulator::enter(std::uint32_t v, NodeId e, double via_time) {
  Vehicle& veh = vehicles_[v];
  Edge& edge = edges_[e.index()];
  veh.entered = now_;
  veh.ready = now_ + via_time + edge.free_time;
  veh.head_since = -1;
  edge.queue.push_back(v);
  edge.entered += 1;
  records_[v].route_length += edge.length;
  records_[v].free_flow_time += via_time + edge.free_time;
}

inline void QueueSimulator::arrive(std::uint32_t v, NodeId e) {
  Edge& edge = edges_[e.index()];
  edge.queue.pop_front();
  edge.time_sum += now_ - vehicles_[v].entered;
  edge.left += 1;
  vehicles_[v].driving = false;
  records_[v].arrived = now_;
  --running_;
  arrived_.push_back(records_[v].id);
}

inline void QueueSimulator::close_interval() {
  for (std::size_t i = 0; i < edges_.size(); ++i) {
    Edge& e = edges_[i];
    traffic::EdgeObservation& obs = closed_[i];
    obs.travel_time = e.left > 0 ? e.time_sum / e.left : -1.0;
    obs.mean_speed = obs.travel_time > 0 ? e.length / obs.travel_time : -1.0;
    obs.vehicles = static_cast<double>(e.queue.size());
    obs.entered = e.entered;
    e.time_sum = e.left = e.entered = 0;
  }
}

inline std::optional<navigate::VehiclePosition> QueueSimulator::position(
    const std::string& vehicle) const {
  const auto it = by_name_.find(vehicle);
  if (it == by_name_.end() || !vehicles_[it->second].driving) return std::nullopt;
  const Vehicle& veh = vehicles_[it->second];
  const Edge& edge = edges_[veh.route[veh.index].index()];
  const double share =
      edge.free_time > 0 ? std::clamp((veh.ready - now_) / edge.free_time, 0.0, 1.0) : 0.0;
  return navigate::VehiclePosition{veh.route[veh.index], edge.length * share, veh.route, veh.index};
}

inline std::optional<double> QueueSimulator::signal_wait(ArcId turn) const {
  const road::Connection& c = net_->connections[tg_->connection[turn]];
  if (!c.traffic_light.valid()) return std::nullopt;
  return net_->traffic_lights[c.traffic_light].wait_for_green(
      static_cast<std::size_t>(c.link_index), now_);
}

inline bool QueueSimulator::set_route(const std::string& vehicle, std::span<const NodeId> route) {
  const auto it = by_name_.find(vehicle);
  if (it == by_name_.end() || route.empty()) return false;
  Vehicle& veh = vehicles_[it->second];
  if (!veh.driving || route.front() != veh.route[veh.index]) return false;
  for (std::size_t i = 0; i + 1 < route.size(); ++i) {
    if (!route[i + 1].valid() || route[i + 1].index() >= edges_.size() ||
        !tg_->turn(route[i], route[i + 1]).valid()) {
      return false;
    }
  }
  veh.route.assign(route.begin(), route.end());
  veh.index = 0;
  ++records_[it->second].reroutes;
  return true;
}

static_assert(navigate::TrafficSimulator<QueueSimulator>);

}  // namespace dynroute::sim
