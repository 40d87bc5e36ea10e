// CandidateBuilder: phase a of a decision, the candidates a vehicle is offered at its junction.
//
// Contract
//   build(d, query, search_delay) fills d (a DueDecision whose vehicle, position, clock, seed and
//   target are set):
//     - up to k alternatives (ESX, theta) from the vehicle's edge to its target, avoiding its
//       avoided edges, on the current travel times plus search_delay[head] per turn (the
//       coordinator's snapshot; zeros without coordination); none: d.paths == 0;
//     - alternatives that come back through where they have been are left out by options.loops
//       (the default no_yielding_u_turns: a turnaround without a signal, that yields; no_u_turns:
//       any turnaround; no_revisits: a junction passed twice), while at least one alternative
//       passes the rule; the plan's own way is never left out for it (counted in
//       d.left_out.looping);
//     - with options.earliest_way, the earliest way to the target on the candidates' timeline
//       (TimeDependentDijkstra over RouteTiming::step plus search_delay[head]: each signal within
//       the lookahead waits as its plan gives around the arrival the search predicts; past the
//       lookahead, A* on the alternatives' reverse tree, an admissible bound) is added after them,
//       unless already listed or left out by the loop or lane rules below;
//     - a vehicle on its plan whose edge is filled to at least options.keep_turn_occupancy of its
//       storage changes no lanes: alternatives that leave the edge by a turn other than the
//       plan's that its lane (d.at.lane) does not lead into are left out (counted in
//       d.left_out.turning, before the loop rule; a simulator that does not say the lane has no
//       lane changes to avoid); if no alternative passes both rules, the plan's way is the one
//       candidate;
//     - each alternative becomes a Candidate (make_candidate: Markov prediction from the end of
//       the latest observed interval, arrival-time aware, draws seeded by d.seed), its signal
//       waits and edge entry times from one timeline (RouteTiming) starting when the vehicle
//       leaves its edge; the entry times go to d.entry_times, one row per candidate;
//     - d.plan_time: the current travel time of the plan's own way to the target (infinite if the
//       vehicle is off its plan); once the vehicle's detours are spent (max_detours), that way is
//       a candidate too, and candidates slower than it are left out;
//     - d.paths: the candidates before that cut (fewer than 2: nothing to decide);
//     - with options.saturation > 0, candidates that enter an edge off the vehicle's plan whose
//       occupancy (TrafficState::storage) is at least options.saturation are left out too
//       (counted in d.left_out.saturated; the plan's own way is never left out for it);
//     - with options.hold_gain or hold_share set, d.plan_way: the plan's way built as a
//       candidate (same seed: its draws pair with the others'), for keeps_plan.
//   keeps_plan(d, chosen, options): whether the do-no-harm rule keeps the vehicle on its plan
//   instead of `chosen`: the rule is on, the vehicle is on its plan, chosen is another way, and
//   chosen is faster than the plan's way in fewer than hold_share of the paired draws (by the
//   expected times where there are none) or gains less than hold_gain s of expected time.
//   The context carries SUMO ids (vehicle, edges, next junction, mandatory edges still ahead,
//   avoided edges).
//   build_batch(batch, coordinator, now): the coordinator's snapshot at `now`, then build() of
//   every due decision on options.threads threads (an exception is kept in its d.error), each
//   timed (d.build_seconds). prefetch(policy, batch): a BatchDecisionPolicy's prefetch of the
//   contexts with two candidates or more, its time shared equally among them (build_seconds);
//   DueDecision::own_us() is phase a's time plus phase b's since begin_phase_b().
//   build() reads only the travel times, the Markov chain and d: it is safe on several threads at
//   once, each with its own query, while nothing observes.
//   Complexity: one alternatives query (and one time-dependent search), then O(k * route) plus
//   make_candidate's draws.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <exception>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "dynroute/core/threads.hpp"
#include "dynroute/decision/context.hpp"
#include "dynroute/decision/features.hpp"
#include "dynroute/decision/policy.hpp"
#include "dynroute/ksp/alternatives.hpp"
#include "dynroute/navigate/coordinator.hpp"
#include "dynroute/navigate/options.hpp"
#include "dynroute/navigate/route_timing.hpp"
#include "dynroute/navigate/traffic_state.hpp"
#include "dynroute/navigate/vehicle_tracker.hpp"
#include "dynroute/search/time_dependent.hpp"

namespace dynroute::navigate {

// One due decision of a batch: phase a (CandidateBuilder) fills the context and entry times,
// phase b (the navigator) chooses.
struct DueDecision {
  DueDecision(const std::string& vehicle_name, TrackedVehicle& v, VehiclePosition position,
              NodeId decision_target)
      : name(&vehicle_name), vehicle(&v), at(std::move(position)), target(decision_target) {}

  const std::string* name = nullptr;
  TrackedVehicle* vehicle = nullptr;
  VehiclePosition at;
  double now = 0;  // the simulator's clock (phase a calls no simulator member)
  std::uint64_t seed = 0;
  NodeId target;
  std::size_t paths = 0;
  std::size_t search_nodes = 0;  // nodes the alternatives query touched
  double plan_time = INFINITY;   // of the plan's own way to the target (infinite: off its plan)
  // With the do-no-harm rule (options.hold_*): that way as a candidate (its expected time and
  // draws, the decision's common random numbers); no nodes when off or off the plan.
  decision::Candidate plan_way;
  CandidatesLeftOut left_out;
  decision::DecisionContext context;
  std::vector<std::vector<double>> entry_times;  // per candidate, of its later edges
  std::exception_ptr error;
  double build_seconds = 0;  // phase a's wall time for this decision, its prefetch share too
  std::chrono::steady_clock::time_point concluding;  // when phase b began it

  void begin_phase_b() { concluding = std::chrono::steady_clock::now(); }
  // The decision's own time so far, us: phase a's and phase b's since begin_phase_b().
  double own_us() const {
    const std::chrono::duration<double> b = std::chrono::steady_clock::now() - concluding;
    return 1e6 * (build_seconds + b.count());
  }
};

// A BatchDecisionPolicy gets every context of the batch with two candidates or more at once
// (e.g. a language model's requests sent concurrently); its time is shared out equally among
// them as part of their phase a. Nothing for other policies.
template <class P>
void prefetch(P& policy, std::vector<DueDecision>& batch) {
  if constexpr (decision::BatchDecisionPolicy<P>) {
    std::vector<const decision::DecisionContext*> contexts;
    std::vector<DueDecision*> sent;
    for (DueDecision& d : batch) {
      if (d.error || d.context.candidates.size() < 2) continue;
      contexts.push_back(&d.context);
      sent.push_back(&d);
    }
    if (contexts.empty()) return;
    const auto start = std::chrono::steady_clock::now();
    policy.prefetch(contexts);
    const std::chrono::duration<double> took = std::chrono::steady_clock::now() - start;
    for (DueDecision* d : sent) d->build_seconds += took.count() / static_cast<double>(sent.size());
  }
}

namespace detail {

// The metric of the alternatives searches: current travel times plus each edge's load delay.
struct LoadedTimes {
  const traffic::TravelTimeModel* model;
  const NodeArray<double>* delay;
  double operator()(ArcId a) const noexcept {
    return (*model)(a) + (*delay)[model->turn_graph().graph.head(a)];
  }
};

// The metric of the earliest-way search: a turn reached at `clock` as the candidates' timeline
// takes it (signals at their planned waits within the lookahead), plus its edge's load delay.
struct TimedTurns {
  const RouteTiming* timing;
  const NodeArray<double>* delay;
  const StaticDigraph* graph;
  double start;  // when the vehicle leaves its edge
  double operator()(ArcId a, double clock) const {
    return timing->step(a, clock, start).leave - clock + (*delay)[graph->head(a)];
  }
};

// A lower bound on the earliest way's time left from an edge reached at `clock`: 0 while a signal
// ahead may still wait as planned (within the lookahead), then the alternatives' reverse tree's
// distance on the loaded travel times (exact where it settled, its radius elsewhere), which is
// what every turn from there on costs.
struct TreeBound {
  const ReverseShortestPathTree<StaticDigraph, double>* tree;  // none: no bound
  double start, lookahead;
  double operator()(NodeId v, double clock) const {
    if (!tree || !(clock - start > lookahead)) return 0;
    const double left = tree->settled(v) ? tree->distance_to_target(v) : tree->radius();
    return left * (1 - 1e-9);  // the timeline sums its turns in another order: rounding
  }
};

}  // namespace detail

class CandidateBuilder {
 public:
  // A thread's searches: the alternatives, and the earliest way on the signals' timeline.
  struct Query {
    explicit Query(const StaticDigraph& g) : alternatives(g), earliest(g) {}
    AlternativesQuery<StaticDigraph, double> alternatives;
    TimeDependentDijkstra<StaticDigraph> earliest;
  };

  CandidateBuilder(const road::RoadNetwork& net, const road::TurnGraph& tg,
                   const TrafficState& traffic, const RouteTiming& timing,
                   const NavigatorOptions& options)
      : net_(&net),
        tg_(&tg),
        traffic_(&traffic),
        timing_(&timing),
        o_(&options),
        search_delay_(tg.graph.num_nodes(), 0.0),
        turn_lanes_(road::turn_lanes(net, tg)) {
    for (std::size_t w = 0; w < options.threads; ++w) queries_.emplace_back(tg.graph);
  }

  void build(DueDecision& d, Query& query, const NodeArray<double>& search_delay) const;
  void build_batch(std::vector<DueDecision>& batch, const Coordinator& coordinator, double now);

 private:
  decision::DecisionContext context(const DueDecision& d) const;
  // Whether `path` comes back through where it has been, by options.loops.
  bool loops(std::span<const NodeId> path) const;
  // Whether the vehicle, on its plan, stands in a queue that keeps its turn (keep_turn_occupancy).
  bool in_queue(const DueDecision& d, std::span<const NodeId> own) const;
  // Whether `path` leaves the vehicle's edge by a turn that its lane does not lead into, other
  // than its plan's (`own`); never if the simulator does not say its lane.
  bool needs_lane_change(const DueDecision& d, std::span<const NodeId> own,
                         std::span<const NodeId> path) const;
  void add_alternatives(DueDecision& d, const AlternativesView<double>& paths) const;
  // The earliest way to the target on the timeline (TimedTurns), unless listed or left out by
  // the loop or lane rules.
  void add_earliest_way(DueDecision& d, Query& query, const NodeArray<double>& search_delay) const;
  void add(DueDecision& d, const std::vector<NodeId>& nodes) const;
  void add_plan_candidate(DueDecision& d) const;
  // The plan's own way from the vehicle's edge to the target (empty: it is off its plan).
  static std::span<const NodeId> own_way(const DueDecision& d);
  void limit_detours(DueDecision& d) const;
  void avoid_saturated(DueDecision& d) const;
  template <class Keep>
  static std::size_t keep_candidates(DueDecision& d, const Keep& keep);

  const road::RoadNetwork* net_;
  const road::TurnGraph* tg_;
  const TrafficState* traffic_;
  const RouteTiming* timing_;
  const NavigatorOptions* o_;
  NodeArray<double> search_delay_;      // the batch's snapshot of each edge's peak load delay
  ArcArray<std::uint64_t> turn_lanes_;  // the lanes of each turn's from-edge that lead into it
  std::vector<Query> queries_;          // one per thread
};

// ---------------------------------------------------------------------------------------------
// Implementation

inline void CandidateBuilder::build(DueDecision& d, Query& query,
                                    const NodeArray<double>& search_delay) const {
  AlternativesOptions alt;
  alt.k = o_->k;
  alt.theta = o_->theta;
  const traffic::TravelTimeModel& times = traffic_->current();
  const detail::LoadedTimes loaded{&times, &search_delay};
  const AlternativesView<double> paths = query.alternatives.run(
      loaded, times, d.at.edge, d.target, alt, AllowAll{}, allowed_by(*d.vehicle));
  d.search_nodes = paths.nodes_touched();
  if (paths.size() == 0) return;  // d.paths == 0: the target is cut off
  d.context = context(d);
  add_alternatives(d, paths);
  if (o_->earliest_way) add_earliest_way(d, query, search_delay);
  add_plan_candidate(d);
  d.paths = d.context.candidates.size();
  if (d.paths < 2) return;
  limit_detours(d);  // (the vehicle's detours change only with its own decision, in phase b)
  avoid_saturated(d);
}

inline void CandidateBuilder::build_batch(std::vector<DueDecision>& batch,
                                          const Coordinator& coordinator, double now) {
  coordinator.snapshot(now, search_delay_);
  dynroute::detail::for_each_on_threads(
      batch.size(), queries_.size(), [&](std::size_t i, std::size_t w) {
        const auto start = std::chrono::steady_clock::now();
        try {
          build(batch[i], queries_[w], search_delay_);
        } catch (...) {
          batch[i].error = std::current_exception();
        }
        batch[i].build_seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      });
}

inline decision::DecisionContext CandidateBuilder::context(const DueDecision& d) const {
  const TrackedVehicle& v = *d.vehicle;
  decision::DecisionContext ctx;
  ctx.vehicle = *d.name;
  ctx.time = d.now;
  ctx.current_edge = tg_->sumo_id(*net_, d.at.edge);
  ctx.target_edge = tg_->sumo_id(*net_, d.target);
  const road::Junction& j = net_->junctions[net_->edges[tg_->edge[d.at.edge]].to];
  ctx.next_junction = {j.id, j.type, road::is_signalised(j)};
  // Mandatory edges driven already are met; the policies see the ones still ahead.
  const auto& mandatory = v.preferences.mandatory;
  for (std::size_t m = v.passed; m < mandatory.size(); ++m) {
    ctx.preferences.mandatory.push_back(tg_->sumo_id(*net_, mandatory[m]));
  }
  for (NodeId a : v.preferences.avoid) ctx.preferences.avoid.push_back(tg_->sumo_id(*net_, a));
  return ctx;
}

inline bool CandidateBuilder::loops(std::span<const NodeId> path) const {
  switch (o_->loops) {
    case Loops::allowed:
      return false;
    case Loops::no_yielding_u_turns:
      return road::has_u_turn(*net_, *tg_, path, true);
    case Loops::no_u_turns:
      return road::has_u_turn(*net_, *tg_, path);
    case Loops::no_revisits:
      return road::passes_a_junction_twice(*net_, *tg_, path);
  }
  return false;
}

inline bool CandidateBuilder::in_queue(const DueDecision& d, std::span<const NodeId> own) const {
  return o_->keep_turn_occupancy > 0 && own.size() > 1 &&
         traffic_->storage().occupancy(d.at.edge) >= o_->keep_turn_occupancy;
}

inline bool CandidateBuilder::needs_lane_change(const DueDecision& d, std::span<const NodeId> own,
                                                std::span<const NodeId> path) const {
  if (path.size() < 2 || path[1] == own[1] || !d.at.lane || *d.at.lane >= 64) return false;
  for (ArcId a : tg_->graph.out_arcs(path[0])) {
    if (tg_->graph.head(a) == path[1]) return (turn_lanes_[a] >> *d.at.lane & 1u) == 0;
  }
  return true;
}

inline void CandidateBuilder::add_alternatives(DueDecision& d,
                                               const AlternativesView<double>& paths) const {
  const std::span<const NodeId> own = own_way(d);
  const bool keep_turn = in_queue(d, own);
  const auto turns_off = [&](std::span<const NodeId> path) {
    return keep_turn && needs_lane_change(d, own, path);
  };
  const auto loops_back = [&](std::span<const NodeId> path) {
    return !std::ranges::equal(path, own) && loops(path);  // the plan's way stays
  };
  std::size_t kept = 0, turning = 0, simple = 0;
  for (std::size_t i = 0; i < paths.size(); ++i) {
    turning += turns_off(paths[i].nodes);
    simple += !turns_off(paths[i].nodes) && !loops_back(paths[i].nodes);
  }
  // In a queue with no alternative that passes both rules, the plan's way is the one candidate.
  const bool plan_only = keep_turn && simple == 0;
  for (std::size_t i = 0; i < paths.size(); ++i) {
    const std::span<const NodeId> path = paths[i].nodes;
    if (turns_off(path) || ((simple > 0 || plan_only) && loops_back(path))) continue;
    add(d, std::vector<NodeId>(path.begin(), path.end()));
    ++kept;
  }
  d.left_out.turning = turning;
  d.left_out.looping = paths.size() - turning - kept;
  if (plan_only) add(d, std::vector<NodeId>(own.begin(), own.end()));
}

inline void CandidateBuilder::add_earliest_way(DueDecision& d, Query& query,
                                               const NodeArray<double>& search_delay) const {
  const double start = d.now + timing_->seconds_to_edge_end(d.at);
  const detail::TimedTurns turns{timing_, &search_delay, &tg_->graph, start};
  const detail::TreeBound bound{query.alternatives.reverse_tree(), start, timing_->lookahead()};
  const bool found = query.earliest.run(turns, d.at.edge, d.target, start, AllowAll{},
                                        allowed_by(*d.vehicle), bound);
  d.search_nodes += query.earliest.touched_nodes().size();
  if (!found) return;
  std::vector<NodeId> nodes = query.earliest.path().nodes;
  const std::span<const NodeId> own = own_way(d);
  const bool plan = std::ranges::equal(nodes, own);
  if (!plan && (loops(nodes) || (in_queue(d, own) && needs_lane_change(d, own, nodes)))) return;
  const auto& listed = d.context.candidates;
  if (std::ranges::any_of(listed, [&](const decision::Candidate& c) { return c.nodes == nodes; })) {
    return;
  }
  add(d, nodes);
}

inline void CandidateBuilder::add(DueDecision& d, const std::vector<NodeId>& nodes) const {
  const double to_edge_end = timing_->seconds_to_edge_end(d.at);
  Timeline times = timing_->timeline(nodes, d.now + to_edge_end);
  decision::CandidateOptions options{traffic_->since_observation(d.now) + to_edge_end, o_->samples,
                                     d.seed};
  options.signal_waits = times.waits;
  d.context.candidates.push_back(decision::make_candidate(*net_, *tg_, traffic_->current(),
                                                          &traffic_->markov(), nodes,
                                                          d.context.preferences, options));
  d.entry_times.push_back(std::move(times.entries));
}

inline std::span<const NodeId> CandidateBuilder::own_way(const DueDecision& d) {
  const std::vector<NodeId>& plan = d.vehicle->plan;
  const auto here = std::find(plan.begin(), plan.end(), d.at.edge);
  const auto to = std::find(here, plan.end(), d.target);
  if (to == plan.end()) return {};
  return {here, to + 1};
}

inline void CandidateBuilder::add_plan_candidate(DueDecision& d) const {
  const std::span<const NodeId> way = own_way(d);
  if (way.empty()) return;
  const std::vector<NodeId> own(way.begin(), way.end());
  d.plan_time = timing_->route_time(own);
  if (o_->hold_gain > 0 || o_->hold_share > 0) {
    add(d, own);  // built as the others are, then kept aside
    d.plan_way = std::move(d.context.candidates.back());
    d.context.candidates.pop_back();
    d.entry_times.pop_back();
  }
  if (d.vehicle->detours < o_->max_detours) return;
  auto& candidates = d.context.candidates;
  const bool listed = std::any_of(candidates.begin(), candidates.end(),
                                  [&](const decision::Candidate& c) { return c.nodes == own; });
  if (!listed) add(d, own);
}

// Keeps the candidates (with their entry times) for which keep(candidate) holds; returns how
// many it left out.
template <class Keep>
std::size_t CandidateBuilder::keep_candidates(DueDecision& d, const Keep& keep) {
  auto& candidates = d.context.candidates;
  std::size_t kept = 0;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    if (!keep(candidates[i])) continue;
    if (kept != i) {  // (a vector moved onto itself would be left empty)
      d.entry_times[kept] = std::move(d.entry_times[i]);
      candidates[kept] = std::move(candidates[i]);
    }
    ++kept;
  }
  const std::size_t left_out = candidates.size() - kept;
  candidates.resize(kept);
  d.entry_times.resize(kept);
  return left_out;
}

inline void CandidateBuilder::limit_detours(DueDecision& d) const {
  if (!std::isfinite(d.plan_time) || d.vehicle->detours < o_->max_detours) return;
  keep_candidates(d, [&](const decision::Candidate& c) {
    return timing_->route_time(c.nodes) <= d.plan_time + 1e-9;
  });
}

inline void CandidateBuilder::avoid_saturated(DueDecision& d) const {
  if (o_->saturation <= 0) return;
  const traffic::StorageModel& storage = traffic_->storage();
  const std::vector<NodeId>& plan = d.vehicle->plan;
  const auto enters_saturated = [&](NodeId edge) {
    return storage.occupancy(edge) >= o_->saturation &&
           std::find(plan.begin(), plan.end(), edge) == plan.end();
  };
  d.left_out.saturated = keep_candidates(d, [&](const decision::Candidate& c) {
    return std::none_of(c.nodes.begin() + 1, c.nodes.end(), enters_saturated);
  });
}

inline bool keeps_plan(const DueDecision& d, const decision::Candidate& chosen,
                       const NavigatorOptions& o) {
  const decision::Candidate& plan = d.plan_way;
  if ((o.hold_gain <= 0 && o.hold_share <= 0) || plan.nodes.empty() || chosen.nodes == plan.nodes) {
    return false;
  }
  const std::size_t draws = plan.time_samples.size();
  double wins = chosen.expected_time < plan.expected_time ? 1.0 : 0.0;
  if (draws > 0 && chosen.time_samples.size() == draws) {
    std::size_t faster = 0;
    for (std::size_t s = 0; s < draws; ++s) faster += chosen.time_samples[s] < plan.time_samples[s];
    wins = static_cast<double>(faster) / static_cast<double>(draws);
  }
  return wins < o.hold_share || plan.expected_time - chosen.expected_time < o.hold_gain;
}

}  // namespace dynroute::navigate
