// Navigator<Simulator, Policy>: the dynamic path adjustment loop (the paper's "Dynamic Path
// Adjustment Module") over any TrafficSimulator and any DecisionPolicy. Its parts, each with its
// own contract: TrafficState (observations), VehicleTracker (vehicles, plans, targets),
// CandidateBuilder (phase a of a decision), Coordinator (bookings; a no-op when off),
// RouteTiming (when a route reaches each turn).
//
// Contract
//   control(vehicle, preferences) puts a vehicle under control (before or after it departs): edges
//   it must pass, in order, and edges it must never enter.
//   update(), once after every simulator step:
//     1. Observation (TrafficState::update) when an interval has passed; the coordinator takes
//        each edge's entering flow.
//     2. Global plan: a vehicle that departed gets the free-flow shortest route from its edge
//        through its mandatory edges to its destination, avoiding its avoided edges (one inside a
//        junction: at the first update() it is on an edge). Where none exists it gets a
//        VehicleError (errors()), is released and keeps the simulator's route (unroutable).
//     3. Decisions: a vehicle whose VehicleTracker::readiness is due joins the step's batch, in
//        control order (the others count one_way_on or unchanged). The batch is decided in two
//        phases: a. CandidateBuilder::build on options.threads threads, against the coordinator's
//        snapshot of load delays; a BatchDecisionPolicy then gets every context (prefetch);
//        b. one vehicle after another: its own booking withdrawn, the load delays of the bookings
//        as they stand now added, the policy decides, the route becomes the chosen candidate and
//        the plan beyond the target (VehicleTracker::splice), is set and booked unless the
//        do-no-harm rule keeps the plan (keeps_plan: held), and the sink (if any) gets the
//        context, the decision, whether the simulator took the route, the decision's own time
//        (latency_us: phases a and b, not the sink) and the vehicle's destination. Phase a calls
//        no simulator member and phase b runs in a fixed order: the decisions are the same for
//        any thread count.
//   Routes set are turn-graph paths from the vehicle's edge to its destination; a refused route
//   leaves the vehicle on its own (refused); a vehicle the simulator no longer knows, or lists as
//   vanished, is dropped (vanished). A choice predicted slower than the plan counts a detour.
//   No run ends for one vehicle: a position is read through VehicleTracker::position, which
//   releases a vehicle whose reports stay inconsistent (errors(), counted by cause in
//   stats().released, unroutable ones too); it keeps its route. The core writes no files.
//   Checked (InvalidArgument): the options (navigate/options.hpp and the ledger's), control() of a
//   vehicle twice, the clock (TrafficState::update). An exception from the policy or a
//   prediction propagates from update() (FallbackChain turns a PolicyFailure into a fallback).
//   Complexity per decision: one alternatives query, k candidates, one policy call; per batch
//   with coordination O(nodes) for the snapshot.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "dynroute/core/error.hpp"
#include "dynroute/decision/policy.hpp"
#include "dynroute/navigate/candidate_builder.hpp"
#include "dynroute/navigate/coordinator.hpp"
#include "dynroute/navigate/options.hpp"
#include "dynroute/navigate/route_timing.hpp"
#include "dynroute/navigate/simulator.hpp"
#include "dynroute/navigate/traffic_state.hpp"
#include "dynroute/navigate/vehicle_tracker.hpp"

namespace dynroute::navigate {

template <TrafficSimulator S, decision::DecisionPolicy P>
class Navigator {
 public:
  using Sink = std::function<void(const DecisionRecord&)>;

  Navigator(const road::RoadNetwork& net, const road::TurnGraph& tg, S& sim, P& policy,
            NavigatorOptions options = {}, Sink sink = {});
  Navigator(const Navigator&) = delete;  // its parts point at each other
  Navigator& operator=(const Navigator&) = delete;

  void control(const std::string& vehicle, VehiclePreferences preferences = {});
  void update();
  NavigatorStats stats() const {
    NavigatorStats s = stats_;
    s.released = vehicles_.released();
    return s;
  }
  const std::vector<VehicleError>& errors() const noexcept { return vehicles_.errors(); }
  const traffic::TravelTimeModel& travel_times() const noexcept { return traffic_.current(); }
  const OccupancyLedger& ledger() const noexcept { return coordinator_->ledger(); }

 private:
  std::optional<VehiclePosition> position_of(const std::string& name, TrackedVehicle& v) {
    return vehicles_.position(*sim_, name, v);
  }
  void unroutable(const std::string& name, TrackedVehicle& v, std::pair<NodeId, NodeId> cut,
                  const char* what_it_keeps) {
    vehicles_.fail(name, v, sim_->time(), cut, what_it_keeps);
    ++stats_.unroutable;
  }
  void note_events();
  void vanish(TrackedVehicle& v) {  // gone from the simulator
    if (v.finished) return;         // (released while it was read: counted as that)
    vehicles_.finish(v);
    ++stats_.vanished;
  }
  void plan_departure(const std::string& name, TrackedVehicle& v);
  void book(TrackedVehicle& v, const VehiclePosition& at) {
    coordinator_->book(v.booking, v.plan, sim_->time() + timing_.seconds_to_edge_end(at));
  }
  std::optional<DueDecision> due(const std::string& name, TrackedVehicle& v);
  void decide_batch(std::vector<DueDecision>& batch);
  void conclude(DueDecision& d);
  void apply(DueDecision& d, const decision::Decision& choice);

  S* sim_;
  P* policy_;
  NavigatorOptions o_;
  Sink sink_;
  TrafficState traffic_;
  RouteTiming timing_;
  std::unique_ptr<Coordinator> coordinator_;
  VehicleTracker vehicles_;
  CandidateBuilder builder_;
  std::uint64_t decision_number_ = 0;
  NavigatorStats stats_;
};

// ---------------------------------------------------------------------------------------------
// Implementation

template <TrafficSimulator S, decision::DecisionPolicy P>
Navigator<S, P>::Navigator(const road::RoadNetwork& net, const road::TurnGraph& tg, S& sim,
                           P& policy, NavigatorOptions options, Sink sink)
    : sim_(&sim),
      policy_(&policy),
      o_(options),
      sink_(std::move(sink)),
      traffic_(net, tg, o_.interval, sim.time()),
      timing_(net, tg, traffic_.current(), o_.signal_lookahead, o_.signal_arrival_spread),
      coordinator_(make_coordinator(net, tg, o_.coordination, timing_)),
      vehicles_(net, tg, o_, traffic_.free_flow(), *coordinator_),
      builder_(net, tg, traffic_, timing_, o_) {
  check(o_);
}

template <TrafficSimulator S, decision::DecisionPolicy P>
void Navigator<S, P>::control(const std::string& vehicle, VehiclePreferences preferences) {
  TrackedVehicle& v = vehicles_.control(vehicle, std::move(preferences));
  ++stats_.controlled;
  if (position_of(vehicle, v)) {
    v.departed = true;
    plan_departure(vehicle, v);
  }
}

template <TrafficSimulator S, decision::DecisionPolicy P>
void Navigator<S, P>::update() {
  traffic_.update(*sim_, [this](NodeId edge, const traffic::EdgeObservation& obs) {
    coordinator_->observe(edge, obs, o_.interval);
  });
  note_events();
  std::vector<DueDecision> batch;
  for (const auto& [name, v] : vehicles_.sweep()) {
    if (v->active) {
      if (sim_->time() < v->poll_at) continue;  // it cannot have reached anything new yet
      if (std::optional<DueDecision> d = due(*name, *v)) batch.push_back(std::move(*d));
    } else if (v->departed && !v->finished) {
      plan_departure(*name, *v);  // it was inside a junction when it departed
    }
  }
  if (!batch.empty()) decide_batch(batch);
  vehicles_.erase_finished();
}

template <TrafficSimulator S, decision::DecisionPolicy P>
void Navigator<S, P>::note_events() {
  for (const std::string& name : sim_->departed()) {
    TrackedVehicle* v = vehicles_.find(name);
    if (!v) continue;
    v->departed = true;
    if (!v->active) plan_departure(name, *v);
  }
  const auto leave = [this](const std::string& name, std::size_t& counter) {
    TrackedVehicle* v = vehicles_.find(name);
    if (!v || !v->departed) return;
    vehicles_.finish(*v);
    ++counter;
  };
  for (const std::string& name : sim_->arrived()) leave(name, stats_.arrived);
  for (const std::string& name : sim_->vanished()) leave(name, stats_.vanished);
}

template <TrafficSimulator S, decision::DecisionPolicy P>
void Navigator<S, P>::plan_departure(const std::string& name, TrackedVehicle& v) {
  const std::optional<VehiclePosition> at = position_of(name, v);
  if (!at) return vanish(v);      // gone (or released) before its route could be set
  if (!at->edge.valid()) return;  // inside a junction: planned at the next update()
  v.active = true;
  VehicleTracker::note_mandatory(v, at->edge);
  const auto plan = vehicles_.plan_from(at->edge, v, at->destination());
  if (!plan) return unroutable(name, v, {at->edge, at->destination()}, "its own route");
  if (!sim_->set_route(name, *plan)) {
    ++stats_.refused;
    return;
  }
  v.plan = *plan;
  ++stats_.planned;
  book(v, *at);
}

template <TrafficSimulator S, decision::DecisionPolicy P>
auto Navigator<S, P>::due(const std::string& name, TrackedVehicle& v)
    -> std::optional<DueDecision> {
  std::optional<VehiclePosition> at = position_of(name, v);
  if (!at) {
    vanish(v);
    return std::nullopt;
  }
  VehicleTracker::note_mandatory(v, at->edge);
  if (at->edge.valid()) coordinator_->pass(v.booking, at->edge);
  const auto [readiness, target] =
      vehicles_.readiness(v, *at, {sim_->time(), sim_->step_length(), traffic_.observations()});
  if (readiness == Readiness::one_way_on) ++stats_.one_way_on;
  if (readiness == Readiness::unchanged) ++stats_.unchanged;
  if (readiness != Readiness::due) return std::nullopt;
  return DueDecision(name, v, std::move(*at), target);
}

template <TrafficSimulator S, decision::DecisionPolicy P>
void Navigator<S, P>::decide_batch(std::vector<DueDecision>& batch) {
  ++stats_.batches;
  for (DueDecision& d : batch) {
    d.now = sim_->time();
    d.seed = ++decision_number_;
  }
  builder_.build_batch(batch, *coordinator_, sim_->time());
  prefetch(*policy_, batch);
  for (DueDecision& d : batch) conclude(d);
}

template <TrafficSimulator S, decision::DecisionPolicy P>
void Navigator<S, P>::conclude(DueDecision& d) {
  d.begin_phase_b();
  if (d.error) std::rethrow_exception(d.error);
  TrackedVehicle& v = *d.vehicle;
  stats_.left_out += d.left_out;
  stats_.search_nodes += d.search_nodes;
  if (d.paths == 0) return unroutable(*d.name, v, {d.at.edge, d.target}, "its route");
  if (d.paths < 2) {
    ++stats_.single_route;
    return;
  }
  coordinator_->withdraw(v.booking);  // a vehicle does not delay itself
  coordinator_->add_load_delays(d.context.candidates, d.entry_times);
  if (d.context.candidates.size() < 2) {
    ++stats_.single_route;
    coordinator_->restore(v.booking);
    return;
  }
  decision::Decision choice;
  try {
    choice = policy_->decide(d.context);
  } catch (...) {  // the ledger stays whole: the vehicle keeps its route and its booking
    coordinator_->restore(v.booking);
    throw;
  }
  apply(d, choice);
}

template <TrafficSimulator S, decision::DecisionPolicy P>
void Navigator<S, P>::apply(DueDecision& d, const decision::Decision& choice) {
  TrackedVehicle& v = *d.vehicle;
  v.decided_in = traffic_.observations();  // a choice was offered and made: the unchanged mark
  v.decided_target = d.target;
  const auto& chosen = d.context.candidates[choice.chosen];
  const bool held = keeps_plan(d, chosen, o_);  // do no harm: too little evidence that it gains
  if (!held && timing_.route_time(chosen.nodes) > d.plan_time + 1e-9) {
    ++v.detours;
    ++stats_.detours;
  }
  const std::vector<NodeId> route = vehicles_.splice(chosen.nodes, v, d.at, d.target);
  const bool applied =
      !held && route.back() == d.at.destination() && sim_->set_route(*d.name, route);
  if (applied) {
    ++stats_.applied;
    v.plan = route;
    book(v, d.at);
  } else {
    ++(held ? stats_.held : stats_.refused);
    coordinator_->restore(v.booking);
  }
  ++stats_.decisions;  // (counted once set_route returned: a throw there records no decision)
  if (sink_) {
    sink_(DecisionRecord{*d.name, sim_->time(), d.context, choice, applied, d.own_us(),
                         d.at.destination()});
  }
}

}  // namespace dynroute::navigate
