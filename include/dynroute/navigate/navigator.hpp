// Navigator<Simulator, Policy>: the dynamic path adjustment loop (the paper's "Dynamic Path
// Adjustment Module") over any TrafficSimulator and any DecisionPolicy.
//
// Contract
//   control(vehicle, preferences) puts a vehicle under control (before or after it departs); its
//   preferences are edges it must pass, in order, and edges it must never enter.
//   update(), called once after every simulator step:
//     1. Observation: when the simulator's clock has crossed an observation interval, each edge's
//        observe() is folded into the TravelTimeModel (SUMO-style smoothing) and the
//        MarkovEdgeStates.
//     2. Global plan: a controlled vehicle that departed in the step gets the free-flow shortest
//        route from its edge to its destination through its mandatory edges, avoiding its
//        avoided edges. Where none exists it keeps the simulator's route (counted, no_plan).
//     3. Decisions: a controlled vehicle on an edge (not inside a junction) within
//        decision_distance metres of its end, whose next junction is not decided yet, gets up to k
//        alternatives (ESX, theta) on the current travel times from its edge to the next critical
//        segment (the next mandatory edge it has not driven yet, else the destination), avoiding
//        its avoided edges. With two or more, each becomes a Candidate (make_candidate: Markov
//        prediction, arrival-time aware, draws seeded by the decision's number); the policy
//        decides; the route becomes the chosen candidate followed by the plan beyond the critical
//        segment, and the sink (a callback, if given) receives the context, the decision and
//        whether the simulator took the route.
//   Routes set are paths of the turn graph from the vehicle's edge that end at its destination;
//   a refused route leaves the vehicle on its own (counted, refused); a vehicle the simulator no
//   longer knows is dropped (counted, vanished). The core writes no files.
//   Checked (InvalidArgument): options (k >= 2, decision_distance >= 0, interval > 0); control()
//   of a vehicle twice.
//   Complexity per decision: one alternatives query, k candidates, one policy call.
#pragma once

#include <algorithm>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "dynroute/core/error.hpp"
#include "dynroute/decision/features.hpp"
#include "dynroute/decision/policy.hpp"
#include "dynroute/ksp/alternatives.hpp"
#include "dynroute/navigate/simulator.hpp"
#include "dynroute/road/turn_graph.hpp"
#include "dynroute/search/dijkstra.hpp"
#include "dynroute/traffic/markov.hpp"
#include "dynroute/traffic/travel_time.hpp"

namespace dynroute::navigate {

struct NavigatorOptions {
  double decision_distance = 60;  // m before the end of the edge
  std::size_t k = 3;              // alternatives per decision
  double theta = 0.5;             // their largest similarity
  double interval = 30;           // s between observations (the simulator's observation period)
  std::size_t samples = decision::default_time_samples;  // draws per candidate
};

struct VehiclePreferences {
  std::vector<NodeId> mandatory;  // in order
  std::vector<NodeId> avoid;
};

// What the sink receives for every decision.
struct DecisionRecord {
  const std::string& vehicle;
  double time;
  const decision::DecisionContext& context;
  const decision::Decision& decision;
  bool applied;  // the simulator took the route
};

struct NavigatorStats {
  std::size_t controlled = 0, planned = 0, no_plan = 0, decisions = 0, applied = 0, refused = 0,
              single_route = 0, vanished = 0, arrived = 0;
};

template <TrafficSimulator S, decision::DecisionPolicy P>
class Navigator {
 public:
  using Sink = std::function<void(const DecisionRecord&)>;

  Navigator(const road::RoadNetwork& net, const road::TurnGraph& tg, S& sim, P& policy,
            NavigatorOptions options = {}, Sink sink = {});

  void control(const std::string& vehicle, VehiclePreferences preferences = {});
  void update();
  const NavigatorStats& stats() const noexcept { return stats_; }
  const traffic::TravelTimeModel& travel_times() const noexcept { return model_; }

 private:
  struct Controlled {
    VehiclePreferences preferences;
    std::vector<NodeId> plan;  // the route set last, from the edge it was set on
    NodeId decided;            // the edge whose end junction is decided
    std::size_t passed = 0;    // mandatory edges driven so far (they are passed in order)
    bool active = false;       // departed and not yet arrived or vanished
    bool finished = false;     // arrived or vanished: out of the sweep
  };

  void observe_edges();
  void plan_departure(const std::string& name, Controlled& c);
  void consider(const std::string& name, Controlled& c);
  void decide(const std::string& name, const VehiclePosition& at, Controlled& c);
  double seconds_to_edge_end(const VehiclePosition& at) const;
  // The node filter of a vehicle's searches: everything but its avoided edges.
  static auto allowed_by(const Controlled& c) {
    return [&avoid = c.preferences.avoid](NodeId v) {
      return std::find(avoid.begin(), avoid.end(), v) == avoid.end();
    };
  }
  std::optional<std::vector<NodeId>> route_through(NodeId from, const Controlled& c,
                                                   std::span<const NodeId> stops);
  NodeId critical_segment(const VehiclePosition& at, const Controlled& c) const;
  decision::DecisionContext context(const std::string& name, const VehiclePosition& at,
                                    const Controlled& c, NodeId target,
                                    const AlternativesView<double>& paths);
  std::vector<NodeId> splice(std::span<const NodeId> chosen, const VehiclePosition& at,
                             NodeId target, const Controlled& c);

  const road::RoadNetwork* net_;
  const road::TurnGraph* tg_;
  S* sim_;
  P* policy_;
  NavigatorOptions o_;
  Sink sink_;
  traffic::TravelTimeModel model_;
  traffic::TravelTimeModel free_flow_;
  traffic::MarkovEdgeStates markov_;
  AlternativesQuery<StaticDigraph, double> alternatives_;
  Dijkstra<StaticDigraph, double> search_;
  std::unordered_map<std::string, Controlled> vehicles_;  // node-based: entries never move
  // The vehicles not finished, in control order (a deterministic sweep without lookups).
  std::vector<std::pair<const std::string*, Controlled*>> sweep_;
  double next_observation_;
  std::uint64_t decision_number_ = 0;
  NavigatorStats stats_;
};

// ---------------------------------------------------------------------------------------------
// Implementation

namespace detail {

inline traffic::MarkovOptions markov_options(const NavigatorOptions& o) {
  traffic::MarkovOptions m;
  m.interval = o.interval;
  return m;
}

}  // namespace detail

template <TrafficSimulator S, decision::DecisionPolicy P>
Navigator<S, P>::Navigator(const road::RoadNetwork& net, const road::TurnGraph& tg, S& sim,
                           P& policy, NavigatorOptions options, Sink sink)
    : net_(&net),
      tg_(&tg),
      sim_(&sim),
      policy_(&policy),
      o_(options),
      sink_(std::move(sink)),
      model_(net, tg),
      free_flow_(net, tg),
      markov_(traffic::free_flow_times(net, tg), traffic::edge_classes(net, tg),
              detail::markov_options(o_)),
      alternatives_(tg.graph),
      search_(tg.graph),
      next_observation_(sim.time() + o_.interval) {
  if (o_.k < 2 || !(o_.decision_distance >= 0) || !(o_.interval > 0)) {
    throw InvalidArgument("Navigator: need k >= 2 (got " + std::to_string(o_.k) +
                          "), decision_distance >= 0 and interval > 0");
  }
}

template <TrafficSimulator S, decision::DecisionPolicy P>
void Navigator<S, P>::control(const std::string& vehicle, VehiclePreferences preferences) {
  Controlled c;
  c.preferences = std::move(preferences);
  const auto [it, added] = vehicles_.emplace(vehicle, std::move(c));
  if (!added) {
    throw InvalidArgument("Navigator::control: vehicle '" + vehicle + "' is controlled already");
  }
  sweep_.emplace_back(&it->first, &it->second);
  ++stats_.controlled;
  if (sim_->position(vehicle)) plan_departure(vehicle, it->second);
}

template <TrafficSimulator S, decision::DecisionPolicy P>
void Navigator<S, P>::update() {
  if (sim_->time() >= next_observation_) {
    observe_edges();
    while (next_observation_ <= sim_->time()) next_observation_ += o_.interval;
  }
  for (const std::string& name : sim_->departed()) {
    const auto it = vehicles_.find(name);
    if (it != vehicles_.end() && !it->second.active) plan_departure(name, it->second);
  }
  for (const std::string& name : sim_->arrived()) {
    const auto it = vehicles_.find(name);
    if (it != vehicles_.end() && it->second.active) {
      it->second.active = false;
      it->second.finished = true;
      ++stats_.arrived;
    }
  }
  for (const auto& [name, c] : sweep_) {
    if (c->active) consider(*name, *c);
  }
  std::erase_if(sweep_, [](const auto& entry) { return entry.second->finished; });
}

template <TrafficSimulator S, decision::DecisionPolicy P>
void Navigator<S, P>::observe_edges() {
  for (std::uint32_t v = 0; v < tg_->graph.num_nodes(); ++v) {
    const traffic::EdgeObservation obs = sim_->observe(NodeId(v));
    model_.observe(NodeId(v), obs);
    markov_.observe(NodeId(v), obs);
  }
}

template <TrafficSimulator S, decision::DecisionPolicy P>
std::optional<std::vector<NodeId>> Navigator<S, P>::route_through(NodeId from, const Controlled& c,
                                                                  std::span<const NodeId> stops) {
  const auto allowed = allowed_by(c);
  std::vector<NodeId> route = {from};
  for (NodeId stop : stops) {
    if (stop == route.back()) continue;
    const auto leg = search_.shortest_path(free_flow_, route.back(), stop, AllowAll{}, allowed);
    if (!leg) return std::nullopt;
    route.insert(route.end(), leg->nodes.begin() + 1, leg->nodes.end());
  }
  return route;
}

template <TrafficSimulator S, decision::DecisionPolicy P>
void Navigator<S, P>::plan_departure(const std::string& name, Controlled& c) {
  const std::optional<VehiclePosition> at = sim_->position(name);
  if (!at || !at->edge.valid()) return;
  c.active = true;
  const auto& mandatory = c.preferences.mandatory;
  if (c.passed < mandatory.size() && at->edge == mandatory[c.passed]) ++c.passed;
  std::vector<NodeId> stops(mandatory.begin() + static_cast<std::ptrdiff_t>(c.passed),
                            mandatory.end());
  stops.push_back(at->destination());
  const auto plan = route_through(at->edge, c, stops);
  if (!plan) {
    ++stats_.no_plan;
    c.plan.assign(at->route.begin() + static_cast<std::ptrdiff_t>(at->route_index),
                  at->route.end());
    return;
  }
  if (sim_->set_route(name, *plan)) {
    c.plan = *plan;
    ++stats_.planned;
  } else {
    ++stats_.refused;
  }
}

template <TrafficSimulator S, decision::DecisionPolicy P>
NodeId Navigator<S, P>::critical_segment(const VehiclePosition& at, const Controlled& c) const {
  // The next mandatory edge not driven yet, else the destination.
  const auto& mandatory = c.preferences.mandatory;
  return c.passed < mandatory.size() ? mandatory[c.passed] : at.destination();
}

template <TrafficSimulator S, decision::DecisionPolicy P>
void Navigator<S, P>::consider(const std::string& name, Controlled& c) {
  const std::optional<VehiclePosition> at = sim_->position(name);
  if (!at) {
    c.active = false;
    c.finished = true;
    ++stats_.vanished;
    return;
  }
  const auto& mandatory = c.preferences.mandatory;
  if (c.passed < mandatory.size() && at->edge == mandatory[c.passed]) ++c.passed;
  if (!at->edge.valid() || at->distance_left > o_.decision_distance) return;
  if (c.decided == at->edge || at->route_index + 1 >= at->route.size()) return;
  c.decided = at->edge;
  decide(name, *at, c);
}

template <TrafficSimulator S, decision::DecisionPolicy P>
void Navigator<S, P>::decide(const std::string& name, const VehiclePosition& at, Controlled& c) {
  const NodeId target = critical_segment(at, c);
  const auto allowed = allowed_by(c);
  AlternativesOptions alt;
  alt.k = o_.k;
  alt.theta = o_.theta;
  const AlternativesView<double> paths =
      alternatives_.run(model_, model_, at.edge, target, alt, AllowAll{}, allowed);
  if (paths.size() < 2) {
    ++stats_.single_route;
    return;
  }
  const decision::DecisionContext ctx = context(name, at, c, target, paths);
  const decision::Decision d = policy_->decide(ctx);
  ++stats_.decisions;
  const std::vector<NodeId> route = splice(ctx.candidates[d.chosen].nodes, at, target, c);
  const bool reaches = route.back() == at.destination();
  const bool applied = reaches && sim_->set_route(name, route);
  if (applied) {
    ++stats_.applied;
    c.plan = route;
  } else {
    ++stats_.refused;
  }
  if (sink_) sink_(DecisionRecord{name, sim_->time(), ctx, d, applied});
}

template <TrafficSimulator S, decision::DecisionPolicy P>
double Navigator<S, P>::seconds_to_edge_end(const VehiclePosition& at) const {
  const double speed = model_.length(at.edge) / model_.edge_time(at.edge);
  return at.distance_left / std::max(speed, 0.1);
}

template <TrafficSimulator S, decision::DecisionPolicy P>
decision::DecisionContext Navigator<S, P>::context(const std::string& name,
                                                   const VehiclePosition& at, const Controlled& c,
                                                   NodeId target,
                                                   const AlternativesView<double>& paths) {
  decision::DecisionContext ctx;
  ctx.vehicle = name;
  ctx.time = sim_->time();
  ctx.current_edge = tg_->sumo_id(*net_, at.edge);
  ctx.target_edge = tg_->sumo_id(*net_, target);
  const road::Junction& j = net_->junctions[net_->edges[tg_->edge[at.edge]].to];
  ctx.next_junction = {j.id, j.type, j.type.rfind("traffic_light", 0) == 0};
  // Mandatory edges driven already are met; the policies see the ones still ahead.
  const auto& mandatory = c.preferences.mandatory;
  for (std::size_t m = c.passed; m < mandatory.size(); ++m) {
    ctx.preferences.mandatory.push_back(tg_->sumo_id(*net_, mandatory[m]));
  }
  for (NodeId a : c.preferences.avoid) ctx.preferences.avoid.push_back(tg_->sumo_id(*net_, a));
  // The clock of the predictions starts at the end of the latest observed interval.
  const double since_observation = sim_->time() - (next_observation_ - o_.interval);
  const decision::CandidateOptions options{since_observation + seconds_to_edge_end(at), o_.samples,
                                           ++decision_number_};
  for (std::size_t i = 0; i < paths.size(); ++i) {
    const std::vector<NodeId> nodes(paths[i].nodes.begin(), paths[i].nodes.end());
    ctx.candidates.push_back(
        decision::make_candidate(*net_, *tg_, model_, &markov_, nodes, ctx.preferences, options));
  }
  return ctx;
}

template <TrafficSimulator S, decision::DecisionPolicy P>
std::vector<NodeId> Navigator<S, P>::splice(std::span<const NodeId> chosen,
                                            const VehiclePosition& at, NodeId target,
                                            const Controlled& c) {
  std::vector<NodeId> route(chosen.begin(), chosen.end());
  if (target == at.destination()) return route;
  // Beyond the critical segment: the current plan's remainder from it on.
  const auto from = std::find(c.plan.begin(), c.plan.end(), target);
  if (from != c.plan.end()) {
    route.insert(route.end(), from + 1, c.plan.end());
  } else if (const auto rest = route_through(target, c, std::span(&at.route.back(), 1))) {
    route.insert(route.end(), rest->begin() + 1, rest->end());
  }
  return route;
}

}  // namespace dynroute::navigate
