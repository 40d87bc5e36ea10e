// Navigator<Simulator, Policy>: the dynamic path adjustment loop (the paper's "Dynamic Path
// Adjustment Module") over any TrafficSimulator and any DecisionPolicy.
//
// Contract
//   control(vehicle, preferences) puts a vehicle under control (before or after it departs); its
//   preferences are edges it must pass, in order, and edges it must never enter.
//   update(), called once after every simulator step:
//     1. Observation: when the simulator's clock has crossed an observation interval, each edge's
//        observe() is folded into the TravelTimeModel (SUMO-style smoothing) and the
//        MarkovEdgeStates, and, from a TurnObservingSimulator, each turn's observe_turn() into
//        the TravelTimeModel's turn queues (the searches' metric and the candidates' waits).
//     2. Global plan: a controlled vehicle that departed in the step gets the free-flow shortest
//        route from its edge to its destination through its mandatory edges, avoiding its
//        avoided edges. Where none exists the vehicle gets a VehicleError (errors(): its name,
//        edges and the reason), is released from control and keeps the simulator's route; the
//        others go on (counted, unroutable).
//     3. Decisions: a controlled vehicle on an edge (not inside a junction) within
//        decision_distance metres of its end, whose next junction is not decided yet, is due,
//        unless that junction has only one way on for it (one turn into an edge it may enter)
//        and that edge is at least decision_distance long: there is nothing to choose there,
//        and the next edge's junction decides (counted, one_way_on). A shorter next edge could
//        be crossed between two updates, its junction undecided, so the vehicle decides now.
//        Nor is it due if it made a choice already since the latest observation, for the same
//        target (unless options.redecide_unchanged): the observed travel times are the ones it
//        chose on; only the clock, and with it the signal phases it would meet, has moved on
//        (counted, unchanged). With coordination, loads booked since then wait for the next
//        observation. A junction that offered no choice (a single route) marks nothing.
//        Its target is the next critical segment (the next mandatory edge it has not driven yet,
//        else the destination), or, if that lies further along its plan than options.horizon
//        seconds of free-flow driving, the first plan edge that far ahead (0: no horizon): the
//        rest of the way follows the plan.
//        The step's due vehicles form one batch, in control order, decided in two phases:
//        a. Candidates, on options.threads threads: up to k alternatives (ESX, theta) from the
//           vehicle's edge to its target, avoiding its avoided edges, on the current travel
//           times plus (with coordination) each edge's peak load delay over the next lookahead
//           seconds as the ledger stood when the batch began (a snapshot, in which a vehicle's
//           own booking counts: one vehicle's share of the load); with two or more, each
//           becomes a Candidate (make_candidate: Markov prediction, arrival-time aware, draws
//           seeded by the decision's number, numbered in batch order; a signal the vehicle
//           reaches within signal_lookahead seconds waits what its plan gives at the predicted
//           arrival, later ones the expected red wait).
//        b. Choice, one vehicle after another in batch order: with coordination, the vehicle's own
//           booking leaves the ledger and each candidate's time (expected and every draw) gains
//           the load delay of the ledger as it stands now (earlier choices of the batch
//           included) at each edge's predicted entry time (Candidate::coordination_delay); a
//           vehicle that has made max_detours choices slower than its plan's own way to the target
//           (at the current travel times) is offered only candidates no slower than that way,
//           which is then always one of them (so that no policy, however it chooses, can keep a
//           vehicle circling: after its detours the remaining trip only shrinks while the times
//           hold); the policy decides; the route becomes the chosen candidate followed by the
//           plan beyond the target; the ledger books it; the sink (a callback, if given) receives
//           the context, the decision and whether the simulator took the route.
//        Between the phases, a BatchDecisionPolicy (a language model's, which sends the prompts
//        concurrently) gets every context of the batch as phase a left it (without
//        coordination, exactly what phase b hands to its decide()).
//        Phase a reads only the snapshot and its own seed and calls no simulator member (the
//        simulator need not be thread-safe); phase b runs in a fixed order: the
//        decisions are the same for any thread count.
//   Coordination (options.coordination, navigate/coordination.hpp): every route set is booked as
//   predicted edge entries per time bucket; entries are released as the vehicle leaves an edge,
//   arrives or vanishes. Off, no booking is made and the load delays are 0.
//   Routes set are paths of the turn graph from the vehicle's edge that end at its destination;
//   a refused route leaves the vehicle on its own (counted, refused); a vehicle the simulator no
//   longer knows, or lists as vanished, is dropped (counted, vanished), also before its plan was
//   set; one that departs inside a junction is planned at the first update() it is on an edge.
//   The core writes no files.
//   Polling: a vehicle's position is read at an update only once, driving at
//   options.max_speed_factor times its edge's speed limit, it could have reached its decision
//   zone or the end of its edge since it was last read (0: at every update). A simulator whose
//   vehicles go faster than that can see junctions passed undecided; one that forgets a
//   vehicle without listing it in vanished() has it dropped at its next read.
//   Checked (InvalidArgument): options (k >= 2, decision_distance >= 0, interval > 0,
//   threads >= 1, horizon >= 0, 0 <= max_speed_factor < infinity, the coordination options);
//   control() of a vehicle twice; what the simulator reports: a clock that goes back (or is NaN)
//   between two update() calls, and a position whose edge or route names a node outside the turn
//   graph, whose route_index is past its route or does not hold its edge, or whose distance_left is
//   negative or not finite. An exception from the policy or a candidate's prediction propagates
//   from update() (FallbackChain turns a policy's PolicyFailure into a fallback). Complexity per
//   decision: one alternatives query, k candidates, one policy call; per batch with coordination
//   O(nodes) for the snapshot.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <exception>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <thread>
#include <unordered_map>
#include <utility>
#include <vector>

#include "dynroute/core/error.hpp"
#include "dynroute/decision/features.hpp"
#include "dynroute/decision/policy.hpp"
#include "dynroute/ksp/alternatives.hpp"
#include "dynroute/navigate/coordination.hpp"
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
  double horizon = 300;  // s of free-flow driving along the plan that candidates cover (0: all)
  // Choices predicted slower than the plan a vehicle may make (a Bayesian or language-model
  // policy may have reasons); after them it is offered only candidates no slower than its plan.
  std::size_t max_detours = 3;
  // s ahead within which a signal's wait is the one its own plan gives at the predicted arrival
  // (exact for fixed-time programs); beyond, and with 0, the expected red wait.
  // (90 s: measured in SUMO against 30, 60, 150 and 300, docs/results-discussion.md)
  double signal_lookahead = 90;
  std::size_t threads = 1;  // for the candidates of a batch (results do not depend on it)
  // Decide again although neither the observations nor the target changed since the vehicle's
  // last decision. Off: on Ingolstadt21 (0.3, bayes, 3 seeds, at 783867f) 56 % fewer decisions,
  // the controlled vehicles' time loss 118.6 -> 118.2 s, the others' 143.6 -> 144.5 s.
  bool redecide_unchanged = false;
  // The fastest a vehicle drives, as a multiple of its edge's speed limit (SUMO's default speed
  // factor is capped at 2). A vehicle's position is read again only when, that fast, it could
  // have reached its decision zone or its edge's end; 0 reads every position at every update.
  double max_speed_factor = 2;
  CoordinationOptions coordination;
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

// A vehicle the navigator could not serve, and why (it was released from control).
struct VehicleError {
  std::string vehicle;
  double time = 0;
  std::string message;
};

struct NavigatorStats {
  std::size_t controlled = 0, planned = 0, unroutable = 0, decisions = 0, applied = 0, refused = 0,
              single_route = 0, vanished = 0, arrived = 0, batches = 0, detours = 0;
  std::size_t one_way_on = 0;  // junctions passed undecided: one way on
  std::size_t unchanged = 0;   // junctions passed undecided: no new observation, same target
};

namespace detail {

// The metric of the alternatives searches: current travel times plus each edge's load delay.
struct LoadedTimes {
  const traffic::TravelTimeModel* model;
  const NodeArray<double>* delay;
  double operator()(ArcId a) const noexcept {
    return (*model)(a) + (*delay)[model->turn_graph().graph.head(a)];
  }
};

// Calls work(i, worker) for every i < count, worker w < threads taking i = w, w + threads, ...
// `work` must not throw.
template <class Work>
void for_each_on_threads(std::size_t count, std::size_t threads, const Work& work) {
  threads = std::max<std::size_t>(1, std::min(threads, count));
  std::vector<std::jthread> helpers;
  for (std::size_t w = 1; w < threads; ++w) {
    helpers.emplace_back([&work, w, threads, count] {
      for (std::size_t i = w; i < count; i += threads) work(i, w);
    });
  }
  for (std::size_t i = 0; i < count; i += threads) work(i, 0);
}  // the helpers join here

inline traffic::MarkovOptions markov_options(const NavigatorOptions& o) {
  traffic::MarkovOptions m;
  m.interval = o.interval;
  return m;
}

}  // namespace detail

template <TrafficSimulator S, decision::DecisionPolicy P>
class Navigator {
 public:
  using Sink = std::function<void(const DecisionRecord&)>;

  Navigator(const road::RoadNetwork& net, const road::TurnGraph& tg, S& sim, P& policy,
            NavigatorOptions options = {}, Sink sink = {});

  void control(const std::string& vehicle, VehiclePreferences preferences = {});
  void update();
  const NavigatorStats& stats() const noexcept { return stats_; }
  const std::vector<VehicleError>& errors() const noexcept { return errors_; }
  const traffic::TravelTimeModel& travel_times() const noexcept { return model_; }
  const OccupancyLedger& ledger() const noexcept { return ledger_; }

 private:
  struct Controlled {
    VehiclePreferences preferences;
    std::vector<NodeId> plan;      // the route set last, from the edge it was set on
    Booking booking;               // its entries in the ledger (with coordination)
    NodeId decided;                // the edge whose end junction is decided
    std::size_t passed = 0;        // mandatory edges driven so far (they are passed in order)
    std::size_t detours = 0;       // choices predicted slower than the plan they replaced
    std::uint64_t decided_in = 0;  // observations_ at its last decision (0: none yet)
    NodeId decided_target;         // the target of its last decision
    double poll_at = -INFINITY;    // the simulator's time before which its position is not read
    bool departed = false;         // the simulator has reported it (or knew it at control())
    bool active = false;           // planned, on the road, not yet arrived or vanished
    bool finished = false;         // arrived, vanished or released: out of the sweep
  };
  // One due decision of a batch: phase a fills context and entry times, phase b concludes.
  struct Due {
    const std::string* name = nullptr;
    Controlled* vehicle = nullptr;
    VehiclePosition at;
    double now = 0;  // the simulator's clock (phase a calls no simulator member)
    std::uint64_t seed = 0;
    NodeId target;
    std::size_t paths = 0;
    double plan_time = INFINITY;  // of the plan's own way to the target (infinite: off its plan)
    decision::DecisionContext context;
    std::vector<std::vector<double>> entry_times;  // per candidate, of its later edges
    std::exception_ptr error;
  };
  using Query = AlternativesQuery<StaticDigraph, double>;

  void observe_edges();
  void check_clock();
  std::optional<VehiclePosition> position_of(const std::string& name) const;
  void plan_departure(const std::string& name, Controlled& c);
  void finish(Controlled& c);
  void fail(const std::string& name, Controlled& c, const std::string& why);
  std::optional<Due> due(const std::string& name, Controlled& c);
  void decide_batch(std::vector<Due>& batch);
  void prepare(Due& d, Query& query) const;
  void conclude(Due& d);
  void add_load_delays(Due& d) const;
  void book(Controlled& c, const std::vector<NodeId>& route, const VehiclePosition& at);
  // Per turn of a route: the signal wait, and the time the vehicle enters the next edge.
  struct Timeline {
    std::vector<double> waits, entries;
  };
  Timeline timeline(std::span<const NodeId> route, double start) const;
  double planned_wait(ArcId turn, double arrival) const;
  double seconds_to_edge_end(const VehiclePosition& at) const;
  // The node filter of a vehicle's searches: everything but its avoided edges.
  static auto allowed_by(const Controlled& c) {
    return [&avoid = c.preferences.avoid](NodeId v) {
      return std::find(avoid.begin(), avoid.end(), v) == avoid.end();
    };
  }
  // Sets c.poll_at: when the vehicle, at options.max_speed_factor times its edge's speed limit,
  // could first reach its decision zone (its junction undecided) or the edge's end, less a step.
  void schedule_poll(Controlled& c, const VehiclePosition& at) const;
  // Whether the junction at the end of `edge` is a choice (see the contract, 3).
  bool decides_at_end_of(NodeId edge, const Controlled& c) const;
  std::vector<NodeId> stops_after(const Controlled& c, std::size_t passed, NodeId dest) const;
  std::optional<std::vector<NodeId>> route_through(NodeId from, const Controlled& c,
                                                   std::span<const NodeId> stops);
  static void note_mandatory(Controlled& c, NodeId edge);
  NodeId critical_segment(const VehiclePosition& at, const Controlled& c) const;
  NodeId target_of(const VehiclePosition& at, const Controlled& c) const;
  decision::DecisionContext context(const Due& d) const;
  decision::Candidate candidate(const Due& d, const std::vector<NodeId>& nodes) const;
  void add_plan_candidate(Due& d) const;
  void limit_detours(Due& d) const;
  double route_time(std::span<const NodeId> route) const;  // at the current travel times
  std::vector<NodeId> splice(std::span<const NodeId> chosen, const Due& d);
  std::string describe(const Controlled& c, NodeId from, NodeId to) const;

  const road::RoadNetwork* net_;
  const road::TurnGraph* tg_;
  S* sim_;
  P* policy_;
  NavigatorOptions o_;
  Sink sink_;
  traffic::TravelTimeModel model_;
  traffic::TravelTimeModel free_flow_;
  traffic::MarkovEdgeStates markov_;
  OccupancyLedger ledger_;
  NodeArray<double> search_delay_;  // the batch's snapshot of each edge's peak load delay
  std::vector<std::unique_ptr<Query>> queries_;  // one per thread
  Dijkstra<StaticDigraph, double> search_;
  std::unordered_map<std::string, Controlled> vehicles_;  // node-based: entries never move
  // The vehicles not finished, in control order (a deterministic sweep without lookups).
  std::vector<std::pair<const std::string*, Controlled*>> sweep_;
  double next_observation_;
  double last_update_ = -INFINITY;  // the simulator's time at the previous update()
  std::uint64_t decision_number_ = 0;
  std::uint64_t observations_ = 1;  // observation intervals folded in, plus one
  NavigatorStats stats_;
  std::vector<VehicleError> errors_;
};

// ---------------------------------------------------------------------------------------------
// Implementation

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
      ledger_(NodeArray<double>(traffic::free_flow_times(net, tg)),
              lane_capacities(net, tg, o_.coordination), o_.coordination),
      search_delay_(tg.graph.num_nodes(), 0.0),
      search_(tg.graph),
      next_observation_(sim.time() + o_.interval) {
  if (o_.k < 2 || !(o_.decision_distance >= 0) || !(o_.interval > 0) || o_.threads < 1 ||
      !(o_.horizon >= 0) || !(o_.max_speed_factor >= 0) || std::isinf(o_.max_speed_factor)) {
    throw InvalidArgument("Navigator: need k >= 2 (got " + std::to_string(o_.k) +
                          "), threads >= 1 (got " + std::to_string(o_.threads) +
                          "), decision_distance >= 0, interval > 0, horizon >= 0 and a finite "
                          "max_speed_factor >= 0 (got " +
                          dynroute::detail::number_to_string(o_.max_speed_factor) + ")");
  }
  for (std::size_t w = 0; w < o_.threads; ++w)
    queries_.push_back(std::make_unique<Query>(tg.graph));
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
  if (position_of(vehicle)) {
    it->second.departed = true;
    plan_departure(vehicle, it->second);
  }
}

template <TrafficSimulator S, decision::DecisionPolicy P>
void Navigator<S, P>::update() {
  check_clock();
  if (sim_->time() >= next_observation_) {
    observe_edges();
    ++observations_;
    while (next_observation_ <= sim_->time()) next_observation_ += o_.interval;
  }
  for (const std::string& name : sim_->departed()) {
    const auto it = vehicles_.find(name);
    if (it == vehicles_.end() || it->second.finished) continue;
    it->second.departed = true;
    if (!it->second.active) plan_departure(name, it->second);
  }
  const auto leave = [this](const std::string& name, std::size_t& counter) {
    const auto it = vehicles_.find(name);
    if (it == vehicles_.end() || it->second.finished || !it->second.departed) return;
    finish(it->second);
    ++counter;
  };
  for (const std::string& name : sim_->arrived()) leave(name, stats_.arrived);
  for (const std::string& name : sim_->vanished()) leave(name, stats_.vanished);
  std::vector<Due> batch;
  for (const auto& [name, c] : sweep_) {
    if (c->active) {
      if (sim_->time() < c->poll_at) continue;  // it cannot have reached anything new yet
      if (std::optional<Due> d = due(*name, *c)) batch.push_back(std::move(*d));
    } else if (c->departed && !c->finished) {
      plan_departure(*name, *c);  // it was inside a junction when it departed
    }
  }
  if (!batch.empty()) decide_batch(batch);
  std::erase_if(sweep_, [](const auto& entry) { return entry.second->finished; });
}

template <TrafficSimulator S, decision::DecisionPolicy P>
void Navigator<S, P>::check_clock() {
  const double now = sim_->time();
  if (!(now >= last_update_)) {
    throw InvalidArgument("Navigator::update: the simulator's time " +
                          dynroute::detail::number_to_string(now) +
                          " s is before the previous update's " +
                          dynroute::detail::number_to_string(last_update_) + " s");
  }
  last_update_ = now;
}

template <TrafficSimulator S, decision::DecisionPolicy P>
std::optional<VehiclePosition> Navigator<S, P>::position_of(const std::string& name) const {
  std::optional<VehiclePosition> at = sim_->position(name);
  if (!at) return at;
  const std::size_t nodes = tg_->graph.num_nodes();
  const auto bad = [&](const std::string& what) {
    return InvalidArgument("Navigator: the simulator reports vehicle '" + name + "' " + what +
                           " (the turn graph has " + std::to_string(nodes) + " edges)");
  };
  if (at->edge.valid() && at->edge.index() >= nodes) {
    throw bad("on edge " + std::to_string(at->edge.value()));
  }
  for (NodeId v : at->route) {
    if (!v.valid() || v.index() >= nodes) throw bad("with route edge " + std::to_string(v.value()));
  }
  if (at->route_index >= at->route.size() && !at->route.empty()) {
    throw bad("at route index " + std::to_string(at->route_index) + " of a route of " +
              std::to_string(at->route.size()) + " edges");
  }
  if (at->edge.valid() && !at->route.empty() && at->route[at->route_index] != at->edge) {
    throw bad("on edge " + std::to_string(at->edge.value()) + " but at route index " +
              std::to_string(at->route_index) + ", which holds edge " +
              std::to_string(at->route[at->route_index].value()));
  }
  if (!(at->distance_left >= 0) || !std::isfinite(at->distance_left)) {
    throw bad("with distance_left " + dynroute::detail::number_to_string(at->distance_left) + " m");
  }
  return at;
}

template <TrafficSimulator S, decision::DecisionPolicy P>
void Navigator<S, P>::observe_edges() {
  for (std::uint32_t v = 0; v < tg_->graph.num_nodes(); ++v) {
    const traffic::EdgeObservation obs = sim_->observe(NodeId(v));
    model_.observe(NodeId(v), obs);
    markov_.observe(NodeId(v), obs);
    if (o_.coordination.enabled && obs.entered >= 0) {
      ledger_.set_background(NodeId(v), obs.entered / o_.interval);
    }
  }
  if constexpr (TurnObservingSimulator<S>) {
    for (std::uint32_t a = 0; a < tg_->graph.num_arcs(); ++a) {
      model_.observe_turn(ArcId(a), sim_->observe_turn(ArcId(a)));
    }
  }
}

template <TrafficSimulator S, decision::DecisionPolicy P>
void Navigator<S, P>::finish(Controlled& c) {
  c.active = false;
  c.finished = true;
  if (c.booking.held) ledger_.drop(c.booking);
  c.plan = {};  // only the name stays (control() of it again is an error)
  c.booking = {};
  c.preferences = {};
}

template <TrafficSimulator S, decision::DecisionPolicy P>
void Navigator<S, P>::fail(const std::string& name, Controlled& c, const std::string& why) {
  errors_.push_back({name, sim_->time(), why});
  ++stats_.unroutable;
  finish(c);
}

template <TrafficSimulator S, decision::DecisionPolicy P>
std::vector<NodeId> Navigator<S, P>::stops_after(const Controlled& c, std::size_t passed,
                                                 NodeId dest) const {
  const auto& mandatory = c.preferences.mandatory;
  std::vector<NodeId> stops(mandatory.begin() + static_cast<std::ptrdiff_t>(passed),
                            mandatory.end());
  stops.push_back(dest);
  return stops;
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
std::string Navigator<S, P>::describe(const Controlled& c, NodeId from, NodeId to) const {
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
  list(" through", c.preferences.mandatory);
  list(" avoiding", c.preferences.avoid);
  return text;
}

template <TrafficSimulator S, decision::DecisionPolicy P>
void Navigator<S, P>::plan_departure(const std::string& name, Controlled& c) {
  const std::optional<VehiclePosition> at = position_of(name);
  if (!at) {  // gone before its route could be set
    finish(c);
    ++stats_.vanished;
    return;
  }
  if (!at->edge.valid()) return;  // inside a junction: planned at the next update()
  c.active = true;
  note_mandatory(c, at->edge);
  const auto plan = route_through(at->edge, c, stops_after(c, c.passed, at->destination()));
  if (!plan) {
    fail(name, c, describe(c, at->edge, at->destination()) + ": it keeps its own route");
    return;
  }
  if (sim_->set_route(name, *plan)) {
    c.plan = *plan;
    ++stats_.planned;
    if (o_.coordination.enabled) book(c, c.plan, *at);
  } else {
    ++stats_.refused;
  }
}

template <TrafficSimulator S, decision::DecisionPolicy P>
void Navigator<S, P>::note_mandatory(Controlled& c, NodeId edge) {
  // Mandatory edges are passed in order: the next one counts once the vehicle is on it.
  const auto& mandatory = c.preferences.mandatory;
  if (c.passed < mandatory.size() && edge == mandatory[c.passed]) ++c.passed;
}

template <TrafficSimulator S, decision::DecisionPolicy P>
NodeId Navigator<S, P>::critical_segment(const VehiclePosition& at, const Controlled& c) const {
  // The next mandatory edge not driven yet, else the destination.
  const auto& mandatory = c.preferences.mandatory;
  return c.passed < mandatory.size() ? mandatory[c.passed] : at.destination();
}

template <TrafficSimulator S, decision::DecisionPolicy P>
NodeId Navigator<S, P>::target_of(const VehiclePosition& at, const Controlled& c) const {
  const NodeId critical = critical_segment(at, c);
  if (o_.horizon <= 0) return critical;
  // Along the plan from the vehicle's edge: the critical segment, or the first edge beyond the
  // horizon, whichever comes first.
  auto it = std::find(c.plan.begin(), c.plan.end(), at.edge);
  if (it == c.plan.end()) return critical;
  double ahead = 0;
  for (++it; it != c.plan.end(); ++it) {
    ahead += free_flow_.edge_time(*it);
    if (*it == critical || ahead >= o_.horizon) return *it;
  }
  return critical;
}

template <TrafficSimulator S, decision::DecisionPolicy P>
auto Navigator<S, P>::due(const std::string& name, Controlled& c) -> std::optional<Due> {
  std::optional<VehiclePosition> at = position_of(name);
  if (!at) {
    finish(c);
    ++stats_.vanished;
    return std::nullopt;
  }
  note_mandatory(c, at->edge);
  if (at->edge.valid()) ledger_.pass(c.booking, at->edge);
  schedule_poll(c, *at);
  if (!at->edge.valid() || at->distance_left > o_.decision_distance) return std::nullopt;
  if (c.decided == at->edge || at->route_index + 1 >= at->route.size()) return std::nullopt;
  c.decided = at->edge;
  schedule_poll(c, *at);  // decided now: only the edge's end matters
  if (!decides_at_end_of(at->edge, c)) {
    ++stats_.one_way_on;
    return std::nullopt;
  }
  const NodeId target = target_of(*at, c);
  if (!o_.redecide_unchanged && c.decided_in == observations_ && c.decided_target == target) {
    ++stats_.unchanged;
    return std::nullopt;
  }
  Due d;
  d.name = &name;
  d.vehicle = &c;
  d.target = target;
  d.at = std::move(*at);
  return d;
}

template <TrafficSimulator S, decision::DecisionPolicy P>
void Navigator<S, P>::schedule_poll(Controlled& c, const VehiclePosition& at) const {
  c.poll_at = -INFINITY;
  if (o_.max_speed_factor == 0 || !at.edge.valid()) return;
  // Nothing is decided on the last edge, nor again on a decided one: only its end matters.
  const bool last = at.route_index + 1 >= at.route.size();
  const double zone = c.decided == at.edge || last ? 0.0 : o_.decision_distance;
  const double gap = at.distance_left - zone;
  const double fastest = o_.max_speed_factor * net_->edge_speed(tg_->edge[at.edge], tg_->classes);
  if (gap <= 0 || !(fastest > 0)) return;
  c.poll_at = sim_->time() + gap / fastest - sim_->step_length();
}

template <TrafficSimulator S, decision::DecisionPolicy P>
bool Navigator<S, P>::decides_at_end_of(NodeId edge, const Controlled& c) const {
  const auto allowed = allowed_by(c);
  std::size_t ways = 0;
  NodeId next;
  for (ArcId turn : tg_->graph.out_arcs(edge)) {
    if (!allowed(tg_->graph.head(turn))) continue;
    ++ways;
    next = tg_->graph.head(turn);
  }
  // No way on at all is left to the search, which reports it.
  return ways != 1 || net_->edge_length(tg_->edge[next]) < o_.decision_distance;
}

template <TrafficSimulator S, decision::DecisionPolicy P>
void Navigator<S, P>::decide_batch(std::vector<Due>& batch) {
  ++stats_.batches;
  if (o_.coordination.enabled) {
    const double now = sim_->time(), until = now + o_.coordination.lookahead;
    for (std::uint32_t v = 0; v < search_delay_.size(); ++v) {
      search_delay_[NodeId(v)] = ledger_.peak_delay(NodeId(v), now, until);
    }
  }
  for (Due& d : batch) {
    d.now = sim_->time();
    d.seed = ++decision_number_;
  }
  detail::for_each_on_threads(batch.size(), queries_.size(), [&](std::size_t i, std::size_t w) {
    try {
      prepare(batch[i], *queries_[w]);
    } catch (...) {
      batch[i].error = std::current_exception();
    }
  });
  if constexpr (decision::BatchDecisionPolicy<P>) {
    std::vector<const decision::DecisionContext*> contexts;
    for (const Due& d : batch) {
      if (!d.error && d.context.candidates.size() >= 2) contexts.push_back(&d.context);
    }
    if (!contexts.empty()) policy_->prefetch(contexts);
  }
  for (Due& d : batch) conclude(d);
}

template <TrafficSimulator S, decision::DecisionPolicy P>
void Navigator<S, P>::prepare(Due& d, Query& query) const {
  AlternativesOptions alt;
  alt.k = o_.k;
  alt.theta = o_.theta;
  const detail::LoadedTimes loaded{&model_, &search_delay_};
  const AlternativesView<double> paths =
      query.run(loaded, model_, d.at.edge, d.target, alt, AllowAll{}, allowed_by(*d.vehicle));
  if (paths.size() == 0) return;  // d.paths == 0: the target is cut off
  d.context = context(d);
  for (std::size_t i = 0; i < paths.size(); ++i) {
    const std::vector<NodeId> nodes(paths[i].nodes.begin(), paths[i].nodes.end());
    d.context.candidates.push_back(candidate(d, nodes));
  }
  add_plan_candidate(d);
  d.paths = d.context.candidates.size();
  if (d.paths < 2) return;
  if (o_.coordination.enabled) {
    const double start = d.now + seconds_to_edge_end(d.at);
    for (const decision::Candidate& c : d.context.candidates) {
      d.entry_times.push_back(timeline(c.nodes, start).entries);
    }
  }
  limit_detours(d);  // (the vehicle's detours change only with its own decision, in phase b)
}

template <TrafficSimulator S, decision::DecisionPolicy P>
void Navigator<S, P>::add_plan_candidate(Due& d) const {
  // The plan's own way to the target, if the vehicle is on its plan (not after a refused route):
  // its current travel time, and, once the vehicle's detours are spent, a candidate.
  const std::vector<NodeId>& plan = d.vehicle->plan;
  const auto here = std::find(plan.begin(), plan.end(), d.at.edge);
  const auto to = std::find(here, plan.end(), d.target);
  if (to == plan.end()) return;
  const std::vector<NodeId> own(here, to + 1);
  d.plan_time = route_time(own);
  if (d.vehicle->detours < o_.max_detours) return;
  auto& candidates = d.context.candidates;
  const bool listed = std::any_of(candidates.begin(), candidates.end(),
                                  [&](const decision::Candidate& c) { return c.nodes == own; });
  if (!listed) candidates.push_back(candidate(d, own));
}

template <TrafficSimulator S, decision::DecisionPolicy P>
double Navigator<S, P>::route_time(std::span<const NodeId> route) const {
  double seconds = 0;
  for (std::size_t i = 0; i + 1 < route.size(); ++i)
    seconds += model_(tg_->turn(route[i], route[i + 1]));
  return seconds;
}

template <TrafficSimulator S, decision::DecisionPolicy P>
void Navigator<S, P>::limit_detours(Due& d) const {
  // Once its detours are spent, a vehicle sees only candidates no slower than its plan.
  if (!std::isfinite(d.plan_time) || d.vehicle->detours < o_.max_detours) return;
  auto& candidates = d.context.candidates;
  std::size_t kept = 0;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    if (route_time(candidates[i].nodes) > d.plan_time + 1e-9) continue;
    if (kept != i) {  // (a vector moved onto itself would be left empty)
      if (!d.entry_times.empty()) d.entry_times[kept] = std::move(d.entry_times[i]);
      candidates[kept] = std::move(candidates[i]);
    }
    ++kept;
  }
  candidates.resize(kept);
  if (!d.entry_times.empty()) d.entry_times.resize(kept);
}

template <TrafficSimulator S, decision::DecisionPolicy P>
void Navigator<S, P>::add_load_delays(Due& d) const {
  for (std::size_t i = 0; i < d.context.candidates.size(); ++i) {
    decision::Candidate& c = d.context.candidates[i];
    double delay = 0;
    for (std::size_t e = 0; e + 1 < c.nodes.size(); ++e) {
      delay += ledger_.delay_at(c.nodes[e + 1], d.entry_times[i][e]);
    }
    c.coordination_delay = delay;
    c.expected_time += delay;
    for (double& draw : c.time_samples) draw += delay;
  }
}

template <TrafficSimulator S, decision::DecisionPolicy P>
void Navigator<S, P>::conclude(Due& d) {
  if (d.error) std::rethrow_exception(d.error);
  Controlled& c = *d.vehicle;
  if (d.paths == 0) {
    fail(*d.name, c, describe(c, d.at.edge, d.target) + ": it keeps its route");
    return;
  }
  if (d.paths < 2) {
    ++stats_.single_route;
    return;
  }
  if (o_.coordination.enabled) {
    if (c.booking.held) ledger_.drop(c.booking);  // a vehicle does not delay itself
    add_load_delays(d);
  }
  if (d.context.candidates.size() < 2) {
    ++stats_.single_route;
    if (o_.coordination.enabled && !c.booking.held) ledger_.hold(c.booking);
    return;
  }
  decision::Decision choice;
  try {
    choice = policy_->decide(d.context);
  } catch (...) {  // the ledger stays whole: the vehicle keeps its route and its booking
    if (o_.coordination.enabled && !c.booking.held) ledger_.hold(c.booking);
    throw;
  }
  ++stats_.decisions;
  c.decided_in = observations_;  // a choice was offered and made: the unchanged rule's mark
  c.decided_target = d.target;
  const auto& chosen = d.context.candidates[choice.chosen];
  if (route_time(chosen.nodes) > d.plan_time + 1e-9) {
    ++c.detours;
    ++stats_.detours;
  }
  const std::vector<NodeId> route = splice(chosen.nodes, d);
  const bool reaches = route.back() == d.at.destination();
  const bool applied = reaches && sim_->set_route(*d.name, route);
  if (applied) {
    ++stats_.applied;
    c.plan = route;
    if (o_.coordination.enabled) book(c, c.plan, d.at);
  } else {
    ++stats_.refused;
    if (o_.coordination.enabled && !c.booking.held) ledger_.hold(c.booking);
  }
  if (sink_) sink_(DecisionRecord{*d.name, sim_->time(), d.context, choice, applied});
}

template <TrafficSimulator S, decision::DecisionPolicy P>
void Navigator<S, P>::book(Controlled& c, const std::vector<NodeId>& route,
                           const VehiclePosition& at) {
  if (c.booking.held) ledger_.drop(c.booking);
  c.booking = ledger_.book(route, timeline(route, sim_->time() + seconds_to_edge_end(at)).entries);
  ledger_.hold(c.booking);
}

template <TrafficSimulator S, decision::DecisionPolicy P>
auto Navigator<S, P>::timeline(std::span<const NodeId> route, double start) const -> Timeline {
  // Leaving route[0] at `start`, then the turns' and edges' current travel times (a turn's
  // queue counted with its junction time, as make_candidate counts it with the turn's delay); a
  // signal reached within signal_lookahead seconds waits as its plan says at that moment, later
  // ones the expected red wait.
  Timeline t;
  t.waits.reserve(route.size() - 1);
  t.entries.reserve(route.size() - 1);
  double clock = start;
  for (std::size_t i = 0; i + 1 < route.size(); ++i) {
    const ArcId turn = tg_->turn(route[i], route[i + 1]);
    if (!turn.valid()) {
      throw InvalidArgument("Navigator: no turn from edge '" + tg_->sumo_id(*net_, route[i]) +
                            "' to edge '" + tg_->sumo_id(*net_, route[i + 1]) + "'");
    }
    const double edge = model_.edge_time(route[i + 1]);
    const double junction = model_(turn) - edge - model_.signal_wait(turn);
    t.waits.push_back(clock - start <= o_.signal_lookahead ? planned_wait(turn, clock)
                                                           : model_.signal_wait(turn));
    t.entries.push_back(clock + junction + t.waits.back());
    clock = t.entries.back() + edge;
  }
  return t;
}

template <TrafficSimulator S, decision::DecisionPolicy P>
double Navigator<S, P>::planned_wait(ArcId turn, double arrival) const {
  // What the signal's own plan makes a vehicle arriving then wait (exact for fixed-time plans);
  // the expected red wait where the turn has no signal plan.
  const road::Connection& c = net_->connections[tg_->connection[turn]];
  if (!c.traffic_light.valid()) return model_.signal_wait(turn);
  const road::TrafficLight& light = net_->traffic_lights[c.traffic_light];
  if (light.phases.empty()) return model_.signal_wait(turn);
  const double wait = light.wait_for_green(static_cast<std::size_t>(c.link_index), arrival);
  return std::isfinite(wait) ? wait : model_.signal_wait(turn);
}

template <TrafficSimulator S, decision::DecisionPolicy P>
double Navigator<S, P>::seconds_to_edge_end(const VehiclePosition& at) const {
  const double speed = model_.length(at.edge) / model_.edge_time(at.edge);
  return at.distance_left / std::max(speed, 0.1);
}

template <TrafficSimulator S, decision::DecisionPolicy P>
decision::DecisionContext Navigator<S, P>::context(const Due& d) const {
  const Controlled& c = *d.vehicle;
  decision::DecisionContext ctx;
  ctx.vehicle = *d.name;
  ctx.time = d.now;
  ctx.current_edge = tg_->sumo_id(*net_, d.at.edge);
  ctx.target_edge = tg_->sumo_id(*net_, d.target);
  const road::Junction& j = net_->junctions[net_->edges[tg_->edge[d.at.edge]].to];
  ctx.next_junction = {j.id, j.type, j.type.rfind("traffic_light", 0) == 0};
  // Mandatory edges driven already are met; the policies see the ones still ahead.
  const auto& mandatory = c.preferences.mandatory;
  for (std::size_t m = c.passed; m < mandatory.size(); ++m) {
    ctx.preferences.mandatory.push_back(tg_->sumo_id(*net_, mandatory[m]));
  }
  for (NodeId a : c.preferences.avoid) ctx.preferences.avoid.push_back(tg_->sumo_id(*net_, a));
  return ctx;
}

template <TrafficSimulator S, decision::DecisionPolicy P>
decision::Candidate Navigator<S, P>::candidate(const Due& d,
                                               const std::vector<NodeId>& nodes) const {
  // The clock of the predictions starts at the end of the latest observed interval.
  const double to_edge_end = seconds_to_edge_end(d.at);
  const double since_observation = d.now - (next_observation_ - o_.interval);
  const Timeline times = timeline(nodes, d.now + to_edge_end);
  decision::CandidateOptions options{since_observation + to_edge_end, o_.samples, d.seed};
  options.signal_waits = times.waits;
  return decision::make_candidate(*net_, *tg_, model_, &markov_, nodes, d.context.preferences,
                                  options);
}

template <TrafficSimulator S, decision::DecisionPolicy P>
std::vector<NodeId> Navigator<S, P>::splice(std::span<const NodeId> chosen, const Due& d) {
  std::vector<NodeId> route(chosen.begin(), chosen.end());
  if (d.target == d.at.destination()) return route;
  // Beyond the target: the current plan's remainder from it on (the target is on the plan, after
  // the vehicle's edge), else a new free-flow route through the mandatory edges after it.
  const Controlled& c = *d.vehicle;
  const auto here = std::find(c.plan.begin(), c.plan.end(), d.at.edge);
  const auto from = std::find(here, c.plan.end(), d.target);
  if (from != c.plan.end()) {
    route.insert(route.end(), from + 1, c.plan.end());
    return route;
  }
  const bool at_mandatory = d.target == critical_segment(d.at, c) && d.target != d.at.destination();
  const std::size_t next = c.passed + (at_mandatory ? 1 : 0);
  if (const auto rest = route_through(d.target, c, stops_after(c, next, d.at.destination()))) {
    route.insert(route.end(), rest->begin() + 1, rest->end());
  }
  return route;
}

}  // namespace dynroute::navigate
