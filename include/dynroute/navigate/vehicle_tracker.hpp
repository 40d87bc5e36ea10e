// VehicleTracker: the controlled vehicles, what the navigator knows of each, and the questions
// asked of one vehicle: is what the simulator reports of it consistent, what is its plan, where
// does its next decision aim, when must its position be read again, is its next junction a choice.
//
// Contract
//   control(name, preferences) adds a vehicle (InvalidArgument if it is controlled already);
//   sweep() lists the vehicles not finished, in control order; erase_finished() drops finished
//   ones from it (their names stay known: control() of one again is an error).
//   fault(name, at): what is wrong with a position the simulator reported, if anything: an edge
//   or route edge outside the turn graph, a route index past the route or not holding the edge,
//   a distance_left negative or not finite (a VehicleError of cause inconsistent naming the
//   vehicle, the value and the edges involved). check(name, at) throws it as InvalidArgument.
//   finish(v) ends a vehicle's control (its booking withdrawn from the coordinator); release(v,
//   error) also records the error (errors()); fail(...) releases an unroutable vehicle:
//   describe(...) and what the vehicle keeps.
//   route_through(from, v, stops): the free-flow shortest route from `from` through every stop in
//   order, avoiding v's avoided edges (nothing if a leg is cut off). plan_from(from, v, dest):
//   through v's mandatory edges not passed yet, then dest.
//   note_mandatory(v, edge): mandatory edges are passed in order; the next one counts once the
//   vehicle is on it. critical_segment(at, v): the next mandatory edge not passed, else the
//   destination. target_of(at, v): the critical segment, or, if it lies further along v's plan
//   than `horizon` seconds of free-flow driving, the first plan edge that far (horizon 0: the
//   critical segment).
//   schedule_poll(v, at, now, step): v.poll_at = when the vehicle, driving max_speed_factor
//   times its edge's speed limit, could first reach its decision zone (its junction undecided,
//   not on its last route edge) or its edge's end, less one step (-inf: read it every update).
//   readiness(v, at, clock): schedules the next poll, then: not_yet unless the vehicle is on an
//   edge within decision_distance of its end, not on its route's last edge, its junction not
//   decided (it is marked decided now); one_way_on unless decides_at_end_of; unchanged if it
//   chose already at clock.observations for the same target (unless redecide_unchanged); else
//   due, with its target_of.
//   decides_at_end_of(edge, v): false only if one turn leads on into an edge v may enter and
//   that edge is at least decision_distance long.
//   splice(chosen, v, at, target): the chosen way to `target`, then the plan's remainder beyond
//   it (or, off the plan, a new free-flow route through the mandatory edges after it).
//   describe(v, from, to): "no route from edge 'a' to 'b' through ... avoiding ...".
//   Complexity: check O(route); route_through one Dijkstra per leg; the rest O(plan) or less.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "dynroute/core/error.hpp"
#include "dynroute/core/format.hpp"
#include "dynroute/navigate/coordinator.hpp"
#include "dynroute/navigate/options.hpp"
#include "dynroute/navigate/simulator.hpp"
#include "dynroute/road/road_network.hpp"
#include "dynroute/road/turn_graph.hpp"
#include "dynroute/search/dijkstra.hpp"
#include "dynroute/traffic/travel_time.hpp"

namespace dynroute::navigate {

// What the navigator knows of one controlled vehicle.
struct TrackedVehicle {
  VehiclePreferences preferences;
  std::vector<NodeId> plan;      // the route set last, from the edge it was set on
  Booking booking;               // its entries in the ledger (with coordination)
  NodeId decided;                // the edge whose end junction is decided
  std::size_t passed = 0;        // mandatory edges driven so far (they are passed in order)
  std::size_t detours = 0;       // choices predicted slower than the plan they replaced
  std::uint64_t decided_in = 0;  // observations at its last decision (0: none yet)
  NodeId decided_target;         // the target of its last decision
  double poll_at = -INFINITY;    // the simulator's time before which its position is not read
  bool departed = false;         // the simulator has reported it (or knew it at control())
  bool active = false;           // planned, on the road, not yet arrived or vanished
  bool finished = false;         // arrived, vanished or released: out of the sweep
};

// Whether a vehicle decides now, and if not, why (see the navigator's contract, 3).
enum class Readiness { not_yet, one_way_on, unchanged, due };
struct ReadinessCheck {
  Readiness readiness = Readiness::not_yet;
  NodeId target;  // with due
};
// The simulator's clock and step, and the observations folded in so far.
struct Clock {
  double now = 0, step = 0;
  std::uint64_t observations = 0;
};

// The node filter of a vehicle's searches: everything but its avoided edges.
inline auto allowed_by(const TrackedVehicle& v) {
  return [&avoid = v.preferences.avoid](NodeId edge) {
    return std::find(avoid.begin(), avoid.end(), edge) == avoid.end();
  };
}

class VehicleTracker {
 public:
  using Sweep = std::vector<std::pair<const std::string*, TrackedVehicle*>>;

  VehicleTracker(const road::RoadNetwork& net, const road::TurnGraph& tg,
                 const NavigatorOptions& options, const traffic::TravelTimeModel& free_flow,
                 Coordinator& coordinator)
      : net_(&net),
        tg_(&tg),
        o_(&options),
        free_flow_(&free_flow),
        coordinator_(&coordinator),
        search_(tg.graph) {}

  TrackedVehicle& control(const std::string& name, VehiclePreferences preferences);
  TrackedVehicle* find(const std::string& name) {
    const auto it = vehicles_.find(name);
    return it == vehicles_.end() || it->second.finished ? nullptr : &it->second;
  }
  const Sweep& sweep() const noexcept { return sweep_; }
  void erase_finished() {
    std::erase_if(sweep_, [](const auto& entry) { return entry.second->finished; });
  }
  const std::vector<VehicleError>& errors() const noexcept { return errors_; }

  std::optional<VehicleError> fault(const std::string& name, const VehiclePosition& at) const;
  void check(const std::string& name, const VehiclePosition& at) const {
    if (auto error = fault(name, at)) throw InvalidArgument(error->message);
  }
  template <TrafficSimulator S>
  std::optional<VehicleError> read(const S& sim, const std::string& name,
                                   std::optional<VehiclePosition>& at) const;
  template <TrafficSimulator S>
  std::optional<VehiclePosition> position(const S& sim, const std::string& name, TrackedVehicle& v);
  void finish(TrackedVehicle& v);
  void release(TrackedVehicle& v, VehicleError error) {
    ++released_[static_cast<std::size_t>(error.cause)];
    errors_.push_back(std::move(error));
    finish(v);
  }
  const std::array<std::size_t, release_cause_count>& released() const noexcept {
    return released_;
  }
  // No route between `cut.first` and `cut.second`: the vehicle keeps `what_it_keeps`.
  void fail(const std::string& name, TrackedVehicle& v, double now, std::pair<NodeId, NodeId> cut,
            const char* what_it_keeps);

  std::optional<std::vector<NodeId>> route_through(NodeId from, const TrackedVehicle& v,
                                                   std::span<const NodeId> stops);
  std::optional<std::vector<NodeId>> plan_from(NodeId from, const TrackedVehicle& v, NodeId dest) {
    return route_through(from, v, stops_after(v, v.passed, dest));
  }
  static void note_mandatory(TrackedVehicle& v, NodeId edge) {
    const auto& mandatory = v.preferences.mandatory;
    if (v.passed < mandatory.size() && edge == mandatory[v.passed]) ++v.passed;
  }
  static NodeId critical_segment(const VehiclePosition& at, const TrackedVehicle& v) {
    const auto& mandatory = v.preferences.mandatory;
    return v.passed < mandatory.size() ? mandatory[v.passed] : at.destination();
  }
  NodeId target_of(const VehiclePosition& at, const TrackedVehicle& v) const;
  void schedule_poll(TrackedVehicle& v, const VehiclePosition& at, double now, double step) const;
  ReadinessCheck readiness(TrackedVehicle& v, const VehiclePosition& at, const Clock& clock) const;
  bool decides_at_end_of(NodeId edge, const TrackedVehicle& v) const;
  std::vector<NodeId> splice(std::span<const NodeId> chosen, const TrackedVehicle& v,
                             const VehiclePosition& at, NodeId target);
  std::string describe(const TrackedVehicle& v, NodeId from, NodeId to) const;

 private:
  static std::vector<NodeId> stops_after(const TrackedVehicle& v, std::size_t passed, NodeId dest) {
    const auto& mandatory = v.preferences.mandatory;
    std::vector<NodeId> stops(mandatory.begin() + static_cast<std::ptrdiff_t>(passed),
                              mandatory.end());
    stops.push_back(dest);
    return stops;
  }

  const road::RoadNetwork* net_;
  const road::TurnGraph* tg_;
  const NavigatorOptions* o_;
  const traffic::TravelTimeModel* free_flow_;
  Coordinator* coordinator_;
  Dijkstra<StaticDigraph, double> search_;
  std::unordered_map<std::string, TrackedVehicle> vehicles_;  // node-based: entries never move
  Sweep sweep_;  // the vehicles not finished, in control order (a sweep without lookups)
  std::vector<VehicleError> errors_;
  std::array<std::size_t, release_cause_count> released_{};  // by ReleaseCause
};

// ---------------------------------------------------------------------------------------------
// Implementation

inline TrackedVehicle& VehicleTracker::control(const std::string& name,
                                               VehiclePreferences preferences) {
  TrackedVehicle v;
  v.preferences = std::move(preferences);
  const auto [it, added] = vehicles_.emplace(name, std::move(v));
  if (!added) {
    throw InvalidArgument("Navigator::control: vehicle '" + name + "' is controlled already");
  }
  sweep_.emplace_back(&it->first, &it->second);
  return it->second;
}

inline std::optional<VehicleError> VehicleTracker::fault(const std::string& name,
                                                         const VehiclePosition& at) const {
  const std::size_t nodes = tg_->graph.num_nodes();
  const auto id = [&](NodeId v) {
    return v.valid() && v.index() < nodes ? tg_->sumo_id(*net_, v) : to_string(v);
  };
  const auto bad = [&](const std::string& what, std::vector<NodeId> edges) {
    VehicleError e{name,
                   0,
                   "Navigator: the simulator reports vehicle '" + name + "' " + what +
                       " (the turn graph has " + std::to_string(nodes) + " edges)",
                   ReleaseCause::inconsistent,
                   {}};
    for (NodeId v : edges) e.edges.push_back(id(v));
    return e;
  };
  if (at.edge.valid() && at.edge.index() >= nodes) return bad("on edge " + to_string(at.edge), {});
  for (NodeId v : at.route) {
    if (!v.valid() || v.index() >= nodes) return bad("with route edge " + to_string(v), {});
  }
  if (at.route_index >= at.route.size() && !at.route.empty()) {
    return bad("at route index " + std::to_string(at.route_index) + " of a route of " +
                   std::to_string(at.route.size()) + " edges",
               {at.edge});
  }
  if (at.edge.valid() && !at.route.empty() && at.route[at.route_index] != at.edge) {
    return bad("on edge " + to_string(at.edge) + " but at route index " +
                   std::to_string(at.route_index) + ", which holds edge " +
                   to_string(at.route[at.route_index]),
               {at.edge, at.route[at.route_index]});
  }
  if (!(at.distance_left >= 0) || !std::isfinite(at.distance_left)) {
    return bad("with distance_left " + dynroute::detail::number_to_string(at.distance_left) + " m",
               {at.edge});
  }
  return std::nullopt;
}

template <TrafficSimulator S>
std::optional<VehicleError> VehicleTracker::read(const S& sim, const std::string& name,
                                                 std::optional<VehiclePosition>& at) const {
  try {
    at = sim.position(name);
  } catch (const Error& e) {
    at.reset();
    return VehicleError{name, sim.time(), e.what(), ReleaseCause::simulator, {}};
  }
  if (!at) return std::nullopt;
  std::optional<VehicleError> error = fault(name, *at);
  if (error) error->time = sim.time();
  return error;
}

template <TrafficSimulator S>
std::optional<VehiclePosition> VehicleTracker::position(const S& sim, const std::string& name,
                                                        TrackedVehicle& v) {
  std::optional<VehiclePosition> at;
  if (!read(sim, name, at)) return at;
  if (std::optional<VehicleError> error = read(sim, name, at)) {  // read once more
    release(v, std::move(*error));
    return std::nullopt;
  }
  return at;
}

inline void VehicleTracker::finish(TrackedVehicle& v) {
  v.active = false;
  v.finished = true;
  coordinator_->withdraw(v.booking);
  v.plan = {};  // only the name stays (control() of it again is an error)
  v.booking = {};
  v.preferences = {};
}

inline void VehicleTracker::fail(const std::string& name, TrackedVehicle& v, double now,
                                 std::pair<NodeId, NodeId> cut, const char* what_it_keeps) {
  std::string why = describe(v, cut.first, cut.second) + ": it keeps " + what_it_keeps;
  release(v, {name,
              now,
              std::move(why),
              ReleaseCause::unroutable,
              {tg_->sumo_id(*net_, cut.first), tg_->sumo_id(*net_, cut.second)}});
}

inline std::optional<std::vector<NodeId>> VehicleTracker::route_through(
    NodeId from, const TrackedVehicle& v, std::span<const NodeId> stops) {
  const auto allowed = allowed_by(v);
  std::vector<NodeId> route = {from};
  for (NodeId stop : stops) {
    if (stop == route.back()) continue;
    const auto leg = search_.shortest_path(*free_flow_, route.back(), stop, AllowAll{}, allowed);
    if (!leg) return std::nullopt;
    route.insert(route.end(), leg->nodes.begin() + 1, leg->nodes.end());
  }
  return route;
}

inline NodeId VehicleTracker::target_of(const VehiclePosition& at, const TrackedVehicle& v) const {
  const NodeId critical = critical_segment(at, v);
  if (o_->horizon <= 0) return critical;
  auto it = std::find(v.plan.begin(), v.plan.end(), at.edge);
  if (it == v.plan.end()) return critical;
  double ahead = 0;
  for (++it; it != v.plan.end(); ++it) {
    ahead += free_flow_->edge_time(*it);
    if (*it == critical || ahead >= o_->horizon) return *it;
  }
  return critical;
}

inline void VehicleTracker::schedule_poll(TrackedVehicle& v, const VehiclePosition& at, double now,
                                          double step) const {
  v.poll_at = -INFINITY;
  if (o_->max_speed_factor == 0 || !at.edge.valid()) return;
  const bool last = at.route_index + 1 >= at.route.size();
  const double zone = v.decided == at.edge || last ? 0.0 : o_->decision_distance;
  const double gap = at.distance_left - zone;
  const double fastest = o_->max_speed_factor * net_->edge_speed(tg_->edge[at.edge], tg_->classes);
  if (gap <= 0 || !(fastest > 0)) return;
  v.poll_at = now + gap / fastest - step;
}

inline ReadinessCheck VehicleTracker::readiness(TrackedVehicle& v, const VehiclePosition& at,
                                                const Clock& clock) const {
  schedule_poll(v, at, clock.now, clock.step);
  if (!at.edge.valid() || at.distance_left > o_->decision_distance) return {};
  if (v.decided == at.edge || at.route_index + 1 >= at.route.size()) return {};
  v.decided = at.edge;
  schedule_poll(v, at, clock.now, clock.step);  // decided now: only the edge's end matters
  if (!decides_at_end_of(at.edge, v)) return {Readiness::one_way_on, {}};
  const NodeId target = target_of(at, v);
  if (!o_->redecide_unchanged && v.decided_in == clock.observations && v.decided_target == target) {
    return {Readiness::unchanged, {}};
  }
  return {Readiness::due, target};
}

inline bool VehicleTracker::decides_at_end_of(NodeId edge, const TrackedVehicle& v) const {
  const auto allowed = allowed_by(v);
  std::size_t ways = 0;
  NodeId next;
  for (ArcId turn : tg_->graph.out_arcs(edge)) {
    if (!allowed(tg_->graph.head(turn))) continue;
    ++ways;
    next = tg_->graph.head(turn);
  }
  // No way on at all is left to the search, which reports it.
  return ways != 1 || net_->edge_length(tg_->edge[next]) < o_->decision_distance;
}

inline std::vector<NodeId> VehicleTracker::splice(std::span<const NodeId> chosen,
                                                  const TrackedVehicle& v,
                                                  const VehiclePosition& at, NodeId target) {
  std::vector<NodeId> route(chosen.begin(), chosen.end());
  if (target == at.destination()) return route;
  const auto here = std::find(v.plan.begin(), v.plan.end(), at.edge);
  const auto from = std::find(here, v.plan.end(), target);
  if (from != v.plan.end()) {
    route.insert(route.end(), from + 1, v.plan.end());
    return route;
  }
  const bool at_mandatory = target == critical_segment(at, v) && target != at.destination();
  const std::size_t next = v.passed + (at_mandatory ? 1 : 0);
  if (const auto rest = route_through(target, v, stops_after(v, next, at.destination()))) {
    route.insert(route.end(), rest->begin() + 1, rest->end());
  }
  return route;
}

inline std::string VehicleTracker::describe(const TrackedVehicle& v, NodeId from, NodeId to) const {
  std::string text =
      "no route from edge '" + tg_->sumo_id(*net_, from) + "' to '" + tg_->sumo_id(*net_, to) + "'";
  const auto list = [&](const char* what, const std::vector<NodeId>& edges) {
    if (edges.empty()) return;
    text += what;
    for (std::size_t i = 0; i < edges.size(); ++i) {
      text += i == 0 ? " '" : ", '";
      text += tg_->sumo_id(*net_, edges[i]) + "'";
    }
  };
  list(" through", v.preferences.mandatory);
  list(" avoiding", v.preferences.avoid);
  return text;
}

}  // namespace dynroute::navigate
