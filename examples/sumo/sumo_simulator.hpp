// SumoSimulator<Api>: SUMO as a navigate::TrafficSimulator, through libsumo (in-process) or
// libtraci (TCP to a sumo process): the two share one C++ API in two namespaces, so the adapter is
// a template over a struct naming them and their exception type, Error (see backend_*.cpp). SUMO
// stays out of the core library.
//
// Contract
//   start(args) starts SUMO with the command line `args` ("sumo", options...); step() advances one
//   step and collects the departed and arrived vehicles and the vehicles that started a teleport
//   (listed in vanished(): SUMO moves them on without driving; the navigator drops them);
//   finished() once SUMO expects no more vehicles; close() ends SUMO (also on destruction).
//   position(v): nothing if SUMO no longer knows v; its edge (invalid on an internal junction edge,
//   while teleporting, or on another edge than its route index holds, as when it overtakes on the
//   opposite direction's lane: internal edges never reach the navigator), the distance to the
//   lane's end, the lane's index (lane_index of its id), its route (edge ids mapped to the turn
//   graph, internal edges left out: a trip may depart from one; cached per vehicle, read again when
//   SUMO's route id changes or its route index does not hold the edge) and route index (in that
//   route). running(): vehicles departed and not arrived yet (those in a teleport included).
//   observe(edge), unless constructed with observing = false (no navigator: nothing is read,
//   observe() stays unknown): every step the adapter accumulates each edge's vehicle-weighted mean
//   speed (reading only the edges SUMO's vehicles are on: the others hold none); at each
//   observation_period it closes an interval (mean speed, mean vehicles, travel time = length /
//   mean speed where there were vehicles, the speed at least kCrawl), and observe() returns the
//   latest closed interval (negative: unknown). observe_turn(turn): the library's
//   traffic::TurnQueueEstimator (traffic/turn_queues.hpp), fed every step with SUMO's halting
//   vehicles in the car lanes of the edges it observes (those holding vehicles), closed with the
//   same interval. on_vehicle_edges(listener): while observing, every step calls listener(vehicle,
//   edge) for each vehicle SUMO runs, with the edge Vehicle::getRoadID names (invalid for an
//   internal edge or while teleporting), from the reads the observation makes anyway (the
//   driver's DecisionOutcomes). signal_wait(turn): 0 while the turn's link shows green, else the
//   seconds to the light's next switch (a lower bound); nothing for an unsignalised turn.
//   set_route(v, route): SUMO's setRoute, skipped (true) when the route is the rest of the one
//   position() last read (a decision that keeps the plan; the same outcomes, a Grid 4x4 and an
//   Ingolstadt21 run compared); false (nothing changed) when SUMO refuses it (counted in
//   refused_routes()). Checked: a SUMO error while starting or stepping propagates as
//   libsumo::TraCIException or libsumo::FatalTraCIError (the caller reports it); an edge id SUMO
//   reports that the net does not have throws dynroute::UnknownId.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "dynroute/navigate/simulator.hpp"
#include "dynroute/road/road_network.hpp"
#include "dynroute/road/turn_graph.hpp"
#include "dynroute/traffic/turn_queues.hpp"

namespace sumo_driver {

using namespace dynroute;

// m/s: the slowest mean speed an interval's travel time assumes where vehicles stood (SUMO
// reports 0 for a queue at a stop line; its length / 0 would be infinite).
inline constexpr double kCrawl = 0.1;

// The index of a lane from SUMO's lane id, EDGE_INDEX ("-24#1_2": 2); nothing if the id does
// not end so.
inline std::optional<std::uint32_t> lane_index(std::string_view lane_id) {
  const std::size_t underscore = lane_id.rfind('_');
  if (underscore == std::string_view::npos || underscore + 1 == lane_id.size()) return {};
  std::uint32_t index = 0;
  for (const char c : lane_id.substr(underscore + 1)) {
    if (c < '0' || c > '9' || index > 1000000) return {};
    index = index * 10 + static_cast<std::uint32_t>(c - '0');
  }
  return index;
}

template <class Api>
class SumoSimulator {
 public:
  SumoSimulator(const road::RoadNetwork& net, const road::TurnGraph& tg,
                double observation_period = 30, bool observing = true);
  ~SumoSimulator() {
    try {
      close();
    } catch (...) {  // a destructor must not throw; drive() closes and reports it
    }
  }
  SumoSimulator(const SumoSimulator&) = delete;
  SumoSimulator& operator=(const SumoSimulator&) = delete;

  void start(const std::vector<std::string>& args);
  void step();
  bool finished() const { return Api::Simulation::getMinExpectedNumber() <= 0; }
  void close();

  double time() const { return now_; }
  double step_length() const { return step_length_; }
  const std::vector<std::string>& departed() const { return departed_; }
  const std::vector<std::string>& arrived() const { return arrived_; }
  const std::vector<std::string>& vanished() const { return vanished_; }
  std::optional<navigate::VehiclePosition> position(const std::string& vehicle) const;
  traffic::EdgeObservation observe(NodeId edge) const { return closed_[edge.index()]; }
  std::optional<double> observe_turn(ArcId turn) const { return queues_.excess(turn); }
  std::optional<double> signal_wait(ArcId turn) const;
  bool set_route(const std::string& vehicle, std::span<const NodeId> route);
  using EdgeListener = std::function<void(const std::string& vehicle, NodeId edge)>;
  void on_vehicle_edges(EdgeListener listener) { edge_listener_ = std::move(listener); }
  // SUMO's Vehicle::setParameter (e.g. "device.rerouting.period" for one vehicle).
  void set_parameter(const std::string& vehicle, const std::string& key, const std::string& value) {
    Api::Vehicle::setParameter(vehicle, key, value);
  }

  // Whether the vehicle's class is one of `classes` and it has no stops (the navigator may route
  // it); false if SUMO does not know it.
  bool routable(const std::string& vehicle, const std::vector<std::string>& classes) const {
    try {
      const std::string c = Api::Vehicle::getVehicleClass(vehicle);
      return std::find(classes.begin(), classes.end(), c) != classes.end() &&
             Api::Vehicle::getStops(vehicle).empty();
    } catch (const typename Api::Error&) {
      return false;
    }
  }
  // Vehicles SUMO still expects (running or not yet inserted), and those not yet inserted.
  std::size_t expected() const {
    return static_cast<std::size_t>(Api::Simulation::getMinExpectedNumber());
  }
  std::vector<std::string> pending() const { return Api::Simulation::getPendingVehicles(); }
  // SUMO's version string.
  std::string version() const { return Api::Simulation::getVersion().second; }

  std::size_t refused_routes() const noexcept { return refused_; }
  // Wall time step() spent reading the edges and lanes for the navigator (inside SUMO's API).
  double observe_seconds() const noexcept { return observe_s_; }
  std::size_t running() const { return running_; }
  std::size_t arrived_total() const noexcept { return arrived_total_; }

 private:
  NodeId node_of(const std::string& edge) const;
  struct CachedRoute;
  CachedRoute& route_of(const std::string& vehicle, NodeId edge, std::size_t sumo_index) const;
  bool drives_already(const std::string& vehicle, std::span<const NodeId> route) const;
  double lane_length(const std::string& lane) const;
  void find_occupied();
  void accumulate_edges();
  void accumulate_lanes(std::size_t edge);
  void close_interval();

  const road::RoadNetwork* net_;
  const road::TurnGraph* tg_;
  double period_;
  bool observing_;
  double observe_s_ = 0;
  bool started_ = false;
  double now_ = 0, step_length_ = 1, next_close_ = 0;
  std::size_t running_ = 0;
  std::size_t arrived_total_ = 0, refused_ = 0;
  std::vector<std::string> departed_, arrived_, vanished_;
  std::unordered_map<std::string, NodeId> node_by_edge_;
  std::vector<std::string> edge_ids_;                            // by node
  mutable std::unordered_map<std::string, double> lane_length_;  // a cache of SUMO's lane lengths
  // Each vehicle's route in the turn graph as last read, and SUMO's id of that route. Reading it
  // from SUMO at every position() and mapping its edge ids was most of position()'s time; SUMO
  // also changes routes itself (trips routed at insertion, its devices, rerouters), each time
  // under a new route id, so it is read again when the id changes (or, a guard, where SUMO's
  // route index does not hold the vehicle's edge).
  struct CachedRoute {
    std::vector<NodeId> nodes;      // the route's normal edges
    std::vector<std::size_t> ours;  // by SUMO's route index: the index in nodes (internal edges:
                                    // of the next normal edge)
    std::string id;
    std::size_t last_index = 0;  // in nodes, where position() last found the vehicle
    std::size_t index_of(std::size_t sumo_index) const {
      return sumo_index < ours.size() ? ours[sumo_index] : sumo_index;
    }
  };
  mutable std::unordered_map<std::string, CachedRoute> routes_;
  EdgeListener edge_listener_;
  std::vector<std::uint32_t> occupied_;       // this step's nodes holding a vehicle
  std::vector<std::uint32_t> occupied_mark_;  // by node: the stamp of the step that listed it
  std::uint32_t occupied_stamp_ = 1;
  std::vector<double> speed_time_, vehicle_steps_;  // of the open interval, by node
  double interval_steps_ = 0;
  std::vector<traffic::EdgeObservation> closed_;
  traffic::TurnQueueEstimator queues_;  // fed with the halting vehicles of turn-specific lanes
  std::vector<std::vector<std::string>> lane_ids_;  // by node: of the edges queues_ observes
};

// ---------------------------------------------------------------------------------------------
// Implementation

template <class Api>
SumoSimulator<Api>::SumoSimulator(const road::RoadNetwork& net, const road::TurnGraph& tg,
                                  double observation_period, bool observing)
    : net_(&net), tg_(&tg), period_(observation_period), observing_(observing), queues_(net, tg) {
  if (!(period_ > 0)) {
    throw InvalidArgument("SumoSimulator: observation period " + std::to_string(period_) +
                          " must be > 0");
  }
  const std::size_t n = tg.graph.num_nodes();
  for (std::uint32_t v = 0; v < n; ++v) {
    edge_ids_.push_back(tg.sumo_id(net, NodeId(v)));
    node_by_edge_.emplace(edge_ids_.back(), NodeId(v));
  }
  speed_time_.assign(n, 0.0);
  vehicle_steps_.assign(n, 0.0);
  occupied_mark_.assign(n, 0);
  closed_.assign(n, traffic::EdgeObservation{-1, -1, -1, -1});
  lane_ids_.resize(n);
  for (std::uint32_t v = 0; v < n; ++v) {
    if (!queues_.observed(NodeId(v))) continue;
    const road::EdgeId e = tg.edge[NodeId(v)];
    for (std::uint32_t i = 0; i < net.edges[e].lane_count; ++i) {
      lane_ids_[v].push_back(net.lane(e, i).id);
    }
  }
}

template <class Api>
void SumoSimulator<Api>::start(const std::vector<std::string>& args) {
  Api::Simulation::start(args);
  started_ = true;
  now_ = Api::Simulation::getTime();
  step_length_ = Api::Simulation::getDeltaT();
  next_close_ = now_ + period_;
}

template <class Api>
void SumoSimulator<Api>::close() {
  if (!started_) return;
  started_ = false;
  Api::Simulation::close();
}

template <class Api>
void SumoSimulator<Api>::step() {
  Api::Simulation::step();
  now_ = Api::Simulation::getTime();
  departed_ = Api::Simulation::getDepartedIDList();
  arrived_ = Api::Simulation::getArrivedIDList();
  vanished_ = Api::Simulation::getStartingTeleportIDList();
  for (const std::string& v : arrived_) routes_.erase(v);
  arrived_total_ += arrived_.size();
  // (Vehicle::getIDCount builds the list of every vehicle's id: 1.6 % of a run, every step.)
  const std::size_t in_net = running_ + departed_.size();
  running_ = in_net - std::min(in_net, arrived_.size());
  if (!observing_) return;
  const auto start = std::chrono::steady_clock::now();
  accumulate_edges();
  if (now_ + 1e-9 >= next_close_) {
    close_interval();
    while (next_close_ <= now_ + 1e-9) next_close_ += period_;
  }
  observe_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// The edges that hold a vehicle, each once (in no particular order: every edge's sums are its
// own): SUMO counts a vehicle on the edge its front lane
// belongs to, which is the edge Vehicle::getRoadID names, so an edge no vehicle names holds none.
// One lookup a vehicle instead of one an edge (Bad Hersfeld: 4,057 edges, a few hundred vehicles).
template <class Api>
void SumoSimulator<Api>::find_occupied() {
  occupied_.clear();
  for (const std::string& vehicle : Api::Vehicle::getIDList()) {
    const std::string road = Api::Vehicle::getRoadID(vehicle);
    const auto it = node_by_edge_.find(road);  // internal edges and "" (teleporting) are none
    if (edge_listener_) {
      edge_listener_(vehicle, it == node_by_edge_.end() ? NodeId::invalid() : it->second);
    }
    if (it == node_by_edge_.end()) continue;
    const std::uint32_t v = it->second.index();
    if (occupied_mark_[v] == occupied_stamp_) continue;
    occupied_mark_[v] = occupied_stamp_;
    occupied_.push_back(v);
  }
  if (++occupied_stamp_ == 0) {  // wrapped: no mark may match a later step's stamp
    std::fill(occupied_mark_.begin(), occupied_mark_.end(), 0);
    occupied_stamp_ = 1;
  }
}

template <class Api>
void SumoSimulator<Api>::accumulate_edges() {
  find_occupied();
  for (const std::uint32_t v : occupied_) {
    const int vehicles = Api::Edge::getLastStepVehicleNumber(edge_ids_[v]);
    if (vehicles <= 0) continue;
    speed_time_[v] += vehicles * Api::Edge::getLastStepMeanSpeed(edge_ids_[v]);
    vehicle_steps_[v] += vehicles;
    if (queues_.observed(NodeId(v))) accumulate_lanes(v);
  }
  interval_steps_ += 1;
  queues_.end_step();
}

template <class Api>
void SumoSimulator<Api>::accumulate_lanes(std::size_t edge) {
  const NodeId v(static_cast<std::uint32_t>(edge));
  const std::vector<std::string>& lanes = lane_ids_[edge];
  for (std::uint32_t lane = 0; lane < lanes.size() && lane < 64; ++lane) {
    if ((queues_.car_lanes(v) >> lane & 1u) == 0) continue;
    queues_.add_halting(v, lane, Api::Lane::getLastStepHaltingNumber(lanes[lane]));
  }
}

template <class Api>
void SumoSimulator<Api>::close_interval() {
  for (std::size_t v = 0; v < edge_ids_.size(); ++v) {
    traffic::EdgeObservation& obs = closed_[v];
    obs = {-1, 0, -1, -1};
    if (vehicle_steps_[v] > 0) {
      obs.mean_speed = speed_time_[v] / vehicle_steps_[v];
      obs.vehicles = vehicle_steps_[v] / std::max(1.0, interval_steps_);
      const double length = net_->edge_length(tg_->edge[NodeId(static_cast<std::uint32_t>(v))]);
      // Vehicles that stood all interval long (a queue) are slow, not unknown.
      obs.travel_time = length / std::max(obs.mean_speed, kCrawl);
    }
    speed_time_[v] = 0;
    vehicle_steps_[v] = 0;
  }
  queues_.close_interval();
  interval_steps_ = 0;
}

template <class Api>
NodeId SumoSimulator<Api>::node_of(const std::string& edge) const {
  const auto it = node_by_edge_.find(edge);
  if (it == node_by_edge_.end()) throw UnknownId("edge", edge);
  return it->second;
}

template <class Api>
double SumoSimulator<Api>::lane_length(const std::string& lane) const {
  const auto it = lane_length_.find(lane);
  if (it != lane_length_.end()) return it->second;
  const double length = Api::Lane::getLength(lane);
  lane_length_.emplace(lane, length);
  return length;
}

template <class Api>
std::optional<navigate::VehiclePosition> SumoSimulator<Api>::position(
    const std::string& vehicle) const {
  navigate::VehiclePosition at;
  try {
    const int index = Api::Vehicle::getRouteIndex(vehicle);
    if (index < 0) return std::nullopt;  // not yet inserted
    const std::string road = Api::Vehicle::getRoadID(vehicle);
    const bool on_edge = !road.empty() && road.front() != ':';  // else teleporting or in a junction
    if (on_edge) at.edge = node_of(road);
    CachedRoute& route = route_of(vehicle, at.edge, static_cast<std::size_t>(index));
    at.route = route.nodes;
    at.route_index = route.index_of(static_cast<std::size_t>(index));
    route.last_index = at.route_index;
    // On another edge than its route index holds, even with the route read afresh: it overtakes
    // on the opposite direction's lane. Reported as between edges until it is back.
    if (on_edge && (at.route_index >= at.route.size() || at.route[at.route_index] != at.edge)) {
      at.edge = NodeId::invalid();
      return at;
    }
    if (!on_edge) return at;
    const std::string lane = Api::Vehicle::getLaneID(vehicle);
    at.distance_left = std::max(0.0, lane_length(lane) - Api::Vehicle::getLanePosition(vehicle));
    at.lane = lane_index(lane);
  } catch (const typename Api::Error&) {
    return std::nullopt;  // SUMO does not know the vehicle (any more)
  }
  return at;
}

template <class Api>
auto SumoSimulator<Api>::route_of(const std::string& vehicle, NodeId edge,
                                  std::size_t sumo_index) const -> CachedRoute& {
  CachedRoute& cached = routes_[vehicle];
  std::string id = Api::Vehicle::getRouteID(vehicle);  // a new id for every route SUMO sets
  const std::size_t index = cached.index_of(sumo_index);
  const bool disagrees =
      edge.valid() && (index >= cached.nodes.size() || cached.nodes[index] != edge);
  if (!cached.nodes.empty() && id == cached.id && !disagrees) return cached;
  cached.nodes.clear();
  cached.ours.clear();
  for (const std::string& e : Api::Vehicle::getRoute(vehicle)) {
    cached.ours.push_back(cached.nodes.size());
    // A trip may depart from an internal (junction) edge: it is no turn-graph node.
    if (!e.empty() && e.front() != ':') cached.nodes.push_back(node_of(e));
  }
  cached.id = std::move(id);
  return cached;
}

template <class Api>
std::optional<double> SumoSimulator<Api>::signal_wait(ArcId turn) const {
  const road::Connection& c = net_->connections[tg_->connection[turn]];
  if (!c.traffic_light.valid()) return std::nullopt;
  const std::string& light = net_->traffic_lights[c.traffic_light].id;
  const std::string state = Api::TrafficLight::getRedYellowGreenState(light);
  const auto link = static_cast<std::size_t>(c.link_index);
  if (link < state.size() && road::passes(state[link])) return 0.0;
  return std::max(0.0, Api::TrafficLight::getNextSwitch(light) - now_);
}

// Whether the route asked for is the rest of the vehicle's route as position() last read it.
template <class Api>
bool SumoSimulator<Api>::drives_already(const std::string& vehicle,
                                        std::span<const NodeId> route) const {
  const auto it = routes_.find(vehicle);
  if (it == routes_.end()) return false;
  const CachedRoute& cached = it->second;
  if (cached.last_index > cached.nodes.size()) return false;
  const auto rest = std::span<const NodeId>(cached.nodes).subspan(cached.last_index);
  return std::equal(rest.begin(), rest.end(), route.begin(), route.end());
}

template <class Api>
bool SumoSimulator<Api>::set_route(const std::string& vehicle, std::span<const NodeId> route) {
  if (drives_already(vehicle, route)) return true;
  std::vector<std::string> edges;
  edges.reserve(route.size());
  for (NodeId v : route) {
    if (!v.valid() || v.index() >= edge_ids_.size()) {
      ++refused_;
      return false;
    }
    edges.push_back(edge_ids_[v.index()]);
  }
  try {
    Api::Vehicle::setRoute(vehicle, edges);
    routes_.erase(vehicle);  // read again: SUMO keeps the edges already driven in front
  } catch (const typename Api::Error&) {
    ++refused_;
    return false;
  }
  return true;
}

}  // namespace sumo_driver
