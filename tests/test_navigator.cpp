// Needs ../shared. The navigator over the queue simulator on Grid 4x4, every route it sets checked
// by a wrapper simulator against the turn graph (not by the navigator's own bookkeeping): routes
// start at the vehicle's edge, are paths, end at its destination, pass its mandatory edges and
// avoid its avoided ones; every controlled vehicle arrives; a vehicle that vanishes is skipped and
// counted; a policy that always fails falls back; the same run decides the same twice and on
// 1 or 2 threads; each decision's latency is its own (a slow policy or prefetch shows in it, a
// slow sink does not); on Ingolstadt21, no decision is made on an edge with one way on.
#include <doctest/doctest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <random>
#include <set>
#include <span>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "dynroute/decision/policy.hpp"
#include "dynroute/io/sumo_net.hpp"
#include "dynroute/io/sumo_routes.hpp"
#include "dynroute/navigate/navigator.hpp"
#include "dynroute/sim/queue_simulator.hpp"
#include "support/shared_data.hpp"

namespace test_navigator {

using namespace dynroute;

namespace {

struct Grid {
  road::RoadNetwork net =
      io::read_sumo_net(testing::shared_path("data/resco/grid4x4/grid4x4.net.xml").string());
  road::TurnGraph tg = road::build_turn_graph(net);
  std::vector<io::Demand> demand = io::read_sumo_routes(
      testing::shared_path("data/resco/grid4x4/grid4x4_1.rou.xml").string(), net);
};

// Forwards to the queue simulator; checks every route the navigator sets; can make vehicles
// vanish (unknown to position() from a given time on).
class CheckingSimulator {
 public:
  CheckingSimulator(const Grid& g, sim::QueueSimulator& sim) : g_(g), sim_(sim) {}

  double time() const { return sim_.time(); }
  double step_length() const { return sim_.step_length(); }
  const std::vector<std::string>& departed() const { return sim_.departed(); }
  const std::vector<std::string>& arrived() const { return sim_.arrived(); }
  const std::vector<std::string>& vanished() const { return sim_.vanished(); }
  std::optional<navigate::VehiclePosition> position(const std::string& v) const {
    if (gone.count(v) != 0) return std::nullopt;
    if (fails.count(v) != 0) throw UnknownId("edge", ":J1_0");  // an adapter's own error
    std::optional<navigate::VehiclePosition> at = sim_.position(v);
    const auto lie = lies.find(v);
    if (at && at->edge.valid() && at->route.size() > 1 && lie != lies.end() && lie->second != 0) {
      --lie->second;  // (negative: lies for ever)
      ++told[v];
      at->route_index = (at->route_index + 1) % at->route.size();  // it holds another edge
    }
    return at;
  }
  traffic::EdgeObservation observe(NodeId e) const { return sim_.observe(e); }
  std::optional<double> signal_wait(ArcId a) const { return sim_.signal_wait(a); }

  bool set_route(const std::string& v, std::span<const NodeId> route) {
    const auto at = sim_.position(v);
    REQUIRE(at.has_value());
    ++routes_set;
    if (route.empty() || route.front() != at->edge) ++bad_start;
    for (std::size_t i = 0; i + 1 < route.size(); ++i) {
      bool turn = false;
      for (ArcId a : g_.tg.graph.out_arcs(route[i]))
        turn = turn || g_.tg.graph.head(a) == route[i + 1];
      if (!turn) ++not_a_path;
    }
    if (route.back() != destination.at(v)) ++wrong_end;
    if (const auto m = mandatory.find(v); m != mandatory.end()) {
      if (std::find(route.begin(), route.end(), m->second) == route.end() &&
          drove_mandatory.count(v) == 0) {
        ++misses_mandatory;
      }
    }
    if (const auto a = avoid.find(v); a != avoid.end()) {
      if (std::find(route.begin(), route.end(), a->second) != route.end()) ++enters_avoided;
    }
    return sim_.set_route(v, route);
  }

  // Notes which vehicles are on their mandatory edge, or on their avoided one, now: call after
  // every step (what they drove, not only what they were told).
  void note_positions() {
    for (const auto& [v, m] : mandatory) {
      const auto at = sim_.position(v);
      if (at && at->edge == m) drove_mandatory.insert(v);
    }
    for (const auto& [v, a] : avoid) {
      const auto at = sim_.position(v);
      if (at && at->edge == a) drove_avoided.insert(v);
    }
  }

  std::map<std::string, NodeId> destination, mandatory, avoid;
  std::set<std::string> gone, fails, drove_mandatory, drove_avoided;
  // Positions to report with a route index that does not hold the vehicle's edge, by vehicle, and
  // how many were reported.
  mutable std::map<std::string, int> lies, told;
  int routes_set = 0, bad_start = 0, not_a_path = 0, wrong_end = 0, misses_mandatory = 0,
      enters_avoided = 0;

 private:
  const Grid& g_;
  sim::QueueSimulator& sim_;
};
static_assert(navigate::TrafficSimulator<CheckingSimulator>);

// Bayes, or (adversarial) always the last candidate whatever it breaks: the navigator's own
// filters, not the policy's, must keep the routes legal.
struct MaybeLast {
  bool last = false;
  decision::BayesianPolicy bayes;
  decision::Decision decide(const decision::DecisionContext& ctx) {
    decision::Decision d = bayes.decide(ctx);
    if (last) d.chosen = ctx.candidates.size() - 1;
    return d;
  }
};

struct AlwaysFails {
  std::string_view name() const { return "llm"; }
  decision::Decision decide(const decision::DecisionContext&) {
    throw decision::PolicyFailure("server unreachable");
  }
};

}  // namespace

TEST_CASE("navigated vehicles on Grid 4x4: legal routes to their destinations, all arrive") {
  const Grid g;
  sim::QueueSimulator queue(g.net, g.tg, g.demand);
  CheckingSimulator sim(g, queue);
  MaybeLast policy;
  navigate::NavigatorOptions options;
  SUBCASE("candidates to the critical segment") { options.horizon = 0; }
  SUBCASE("a policy that always takes the last candidate, 20 s horizon") {
    policy.last = true;
    options.horizon = 20;
  }
  SUBCASE("candidates to 20 s ahead on the plan, then the plan") { options.horizon = 20; }
  SUBCASE("coordinated, on two threads") {
    options.coordination.enabled = true;
    options.threads = 2;
  }
  SUBCASE("no alternative passes a junction twice") {
    options.loops = navigate::Loops::no_revisits;
  }
  std::size_t decisions_named = 0, decisions = 0, short_of_target = 0, horizon_targets = 0;
  navigate::Navigator nav(
      g.net, g.tg, sim, policy, options, [&](const navigate::DecisionRecord& r) {
        ++decisions;
        for (const auto& c : r.context.candidates) {
          short_of_target += c.edges.back() != r.context.target_edge ? 1 : 0;
        }
        // A target that is neither the destination nor a mandatory edge comes from the horizon.
        const auto id = [&](NodeId v) { return g.tg.sumo_id(g.net, v); };
        const auto m = sim.mandatory.find(r.vehicle);
        const bool critical = r.context.target_edge == id(sim.destination.at(r.vehicle)) ||
                              (m != sim.mandatory.end() && r.context.target_edge == id(m->second));
        horizon_targets += critical ? 0 : 1;
        bool names_all = true;
        for (std::size_t i = 0; i < r.context.candidates.size(); ++i) {
          names_all = names_all && r.decision.rationale.text.find("path" + std::to_string(i + 1)) !=
                                       std::string::npos;
        }
        decisions_named += names_all ? 1 : 0;
      });
  // Every third vehicle is controlled; some must pass B1B2, some must avoid B2C2.
  const NodeId must = g.tg.node_of(g.net, "B1B2"), never = g.tg.node_of(g.net, "B2C2");
  std::set<std::string> controlled;
  for (std::size_t i = 0; i < g.demand.size(); i += 3) controlled.insert(g.demand[i].id);
  std::size_t with_mandatory = 0, with_avoid = 0;
  while (!queue.finished() && queue.time() < 20000) {
    queue.step();
    for (const std::string& name : queue.departed()) {
      if (controlled.count(name) == 0) continue;
      const auto at = queue.position(name);
      REQUIRE(at.has_value());
      sim.destination[name] = at->destination();
      navigate::VehiclePreferences prefs;
      const auto& route = at->route;
      if (with_mandatory < 40 && at->edge != must && at->destination() != must &&
          std::find(route.begin(), route.end(), never) == route.end()) {
        prefs.mandatory = {must};
        sim.mandatory[name] = must;
        ++with_mandatory;
      } else if (with_avoid < 40 && at->edge != never && at->destination() != never) {
        prefs.avoid = {never};
        sim.avoid[name] = never;
        ++with_avoid;
      }
      nav.control(name, prefs);
    }
    sim.note_positions();
    nav.update();
  }
  INFO("running " << queue.running() << " at " << queue.time() << " s; not a path "
                  << sim.not_a_path << ", wrong end " << sim.wrong_end);
  REQUIRE(queue.finished());
  const navigate::NavigatorStats& st = nav.stats();
  MESSAGE("controlled " << st.controlled << ", planned " << st.planned << ", decisions "
                        << st.decisions << ", applied " << st.applied << ", routes set "
                        << sim.routes_set);
  CHECK(st.controlled == controlled.size());
  CHECK(st.arrived == controlled.size());
  CHECK(st.decisions > 100);
  // Every decision's alternatives search touched at least the nodes of two candidates.
  CHECK(st.search_nodes >= 4 * st.decisions);
  // The grid has no turnarounds; round-the-block alternatives are left out only by no_revisits.
  CHECK((st.left_out.looping > 0) == (options.loops == navigate::Loops::no_revisits));
  CHECK(decisions == st.decisions);
  CHECK(decisions_named == decisions);
  CHECK(sim.routes_set == static_cast<int>(st.planned + st.applied));
  CHECK(st.planned == st.controlled);  // every vehicle got its plan
  CHECK(st.refused == 0);              // and every decision's route reached its destination
  CHECK(st.applied == st.decisions);
  CHECK(sim.drove_avoided.empty());
  CHECK(nav.ledger().total() == 0);  // every booking released by the end
  // Choices predicted slower than the plan: at most max_detours per vehicle, however it chooses.
  CHECK(st.detours <= st.controlled * options.max_detours);
  if (policy.last) CHECK(st.detours > st.controlled);  // the adversary used them
  CHECK(sim.bad_start == 0);
  CHECK(sim.not_a_path == 0);
  CHECK(sim.wrong_end == 0);
  CHECK(sim.misses_mandatory == 0);
  CHECK(sim.enters_avoided == 0);
  CHECK(with_mandatory == 40);
  CHECK(with_avoid == 40);
  CHECK(sim.drove_mandatory.size() == 40);  // and every one of them drove its mandatory edge
  CHECK(short_of_target == 0);              // candidates end at the context's target
  MESSAGE("horizon " << options.horizon << " s: " << horizon_targets << " targets on the plan");
  if (options.horizon == 0) CHECK(horizon_targets == 0);
  if (options.horizon == 20) CHECK(horizon_targets > 100);
}

TEST_CASE("a vanished vehicle is skipped and counted; a failing policy falls back") {
  const Grid g;
  std::vector<io::Demand> demand(g.demand.begin(), g.demand.begin() + 60);
  sim::QueueSimulator queue(g.net, g.tg, demand);
  CheckingSimulator sim(g, queue);
  decision::FallbackChain chain(AlwaysFails{}, decision::RuleBasedPolicy{});
  std::size_t fell_back = 0;
  navigate::Navigator nav(g.net, g.tg, sim, chain, {}, [&](const navigate::DecisionRecord& r) {
    fell_back += r.decision.rationale.fallbacks.size() == 1 &&
                         r.decision.rationale.fallbacks[0] == "llm: server unreachable" &&
                         r.decision.rationale.policy == "rules"
                     ? 1
                     : 0;
  });
  while (!queue.finished() && queue.time() < 20000) {
    queue.step();
    for (const std::string& name : queue.departed()) {
      sim.destination[name] = queue.position(name)->destination();
      nav.control(name);
    }
    if (queue.time() == 100) sim.gone.insert(demand[0].id);  // the first vehicle vanishes
    nav.update();
  }
  CHECK(nav.stats().decisions > 0);
  CHECK(fell_back == nav.stats().decisions);
  REQUIRE(queue.trips()[0].arrived > 100);  // it was still driving when it vanished
  CHECK(nav.stats().vanished == 1);
  CHECK(nav.stats().arrived + nav.stats().vanished == demand.size());
  CHECK_THROWS_AS(nav.control(demand[1].id), InvalidArgument);  // controlled twice
}

// The sleeps of the latency tests below: long against a decision's own work, which under the
// sanitizers on a busy machine has taken 30 ms, so that what they check is where time is
// counted, not how fast the machine is.
constexpr int kPolicyMs = 80, kPrefetchMs = 40, kSinkMs = 250;

// The Bayesian policy, slowed by kPolicyMs on every other call.
struct SlowEveryOther {
  decision::BayesianPolicy bayes;
  std::size_t calls = 0;
  decision::Decision decide(const decision::DecisionContext& context) {
    if (calls++ % 2 == 1) std::this_thread::sleep_for(std::chrono::milliseconds(kPolicyMs));
    return bayes.decide(context);
  }
};

// A batch policy whose prefetch takes kPrefetchMs for each context it is given.
struct SlowPrefetch {
  decision::BayesianPolicy bayes;
  std::size_t prefetched = 0;
  void prefetch(std::span<const decision::DecisionContext* const> batch) {
    prefetched += batch.size();
    std::this_thread::sleep_for(std::chrono::milliseconds(kPrefetchMs) * batch.size());
  }
  decision::Decision decide(const decision::DecisionContext& context) {
    return bayes.decide(context);
  }
};

// The latencies of the first 24 decisions of a Grid 4x4 run, with a sink that takes kSinkMs.
template <class Policy>
std::vector<double> first_latencies(Policy& policy, navigate::NavigatorStats& stats) {
  const Grid g;
  std::vector<io::Demand> demand(g.demand.begin(), g.demand.begin() + 120);
  sim::QueueSimulator queue(g.net, g.tg, demand);
  std::vector<double> latency_us;
  navigate::Navigator nav(g.net, g.tg, queue, policy, {}, [&](const navigate::DecisionRecord& r) {
    latency_us.push_back(r.latency_us);
    std::this_thread::sleep_for(std::chrono::milliseconds(kSinkMs));  // a sink writing slowly
  });
  while (!queue.finished() && queue.time() < 20000 && latency_us.size() < 24) {
    queue.step();
    for (const std::string& name : queue.departed()) nav.control(name);
    nav.update();
  }
  stats = nav.stats();
  return latency_us;
}

TEST_CASE("a decision's latency is its own: a slow policy shows in it, a slow sink does not") {
  SUBCASE("a policy slow on every other call") {
    SlowEveryOther policy;
    navigate::NavigatorStats stats;
    const std::vector<double> latency_us = first_latencies(policy, stats);
    REQUIRE(latency_us.size() >= 20);
    REQUIRE(latency_us.size() == policy.calls);  // one record for each call of the policy
    // Batches of several decisions: phase b of one must not count the others' policy or sink.
    CHECK(stats.batches < stats.decisions);
    for (std::size_t i = 0; i < latency_us.size(); ++i) {
      CAPTURE(i);
      // The policy's sleep is the decision's time, and neither it nor the sink's leaks over.
      if (i % 2 == 1) CHECK(latency_us[i] >= 1000 * kPolicyMs);
      if (i % 2 == 0) CHECK(latency_us[i] < 1000 * kPolicyMs);
    }
  }
  SUBCASE("a batch policy's prefetch is shared out among the decisions it prepared") {
    SlowPrefetch policy;
    navigate::NavigatorStats stats;
    const std::vector<double> latency_us = first_latencies(policy, stats);
    REQUIRE(latency_us.size() >= 20);
    CHECK(policy.prefetched >= latency_us.size());
    for (const double us : latency_us) {
      CHECK(us >= 1000 * kPrefetchMs);                 // its share: kPrefetchMs a context
      CHECK(us < 1000 * (kPrefetchMs + kSinkMs / 2));  // not the sink's kSinkMs
    }
  }
}

TEST_CASE("a due decision's own time: phase a's, then phase b's from its start") {
  const std::string name = "v";
  navigate::TrackedVehicle vehicle;
  navigate::DueDecision d(name, vehicle, navigate::VehiclePosition{}, NodeId(0));
  d.build_seconds = 0.003;
  d.begin_phase_b();
  const double right_away = d.own_us();
  CHECK(right_away >= 3000);
  CHECK(right_away < 3000 + 5000);
  std::this_thread::sleep_for(std::chrono::milliseconds(10));
  CHECK(d.own_us() >= 3000 + 10000);
}

TEST_CASE("a vehicle the simulator loses before its plan is set is counted, the others arrive") {
  const Grid g;
  std::vector<io::Demand> demand(g.demand.begin(), g.demand.begin() + 20);
  sim::QueueSimulator queue(g.net, g.tg, demand);
  CheckingSimulator sim(g, queue);
  sim.gone.insert(demand[3].id);  // unknown to position() from its departure on
  decision::BayesianPolicy bayes;
  navigate::Navigator nav(g.net, g.tg, sim, bayes);
  while (!queue.finished() && queue.time() < 20000) {
    queue.step();
    for (const std::string& name : queue.departed()) {
      if (name != demand[3].id) sim.destination[name] = queue.position(name)->destination();
      nav.control(name);
    }
    nav.update();
  }
  CHECK(nav.stats().controlled == 20);
  CHECK(nav.stats().vanished == 1);
  CHECK(nav.stats().planned == 19);
  CHECK(nav.stats().arrived == 19);  // its arrival in the queue simulator is not counted again
}

TEST_CASE("a report that disagrees is read again; a vehicle whose reports stay wrong is released") {
  const Grid g;
  std::vector<io::Demand> demand(g.demand.begin(), g.demand.begin() + 20);
  sim::QueueSimulator queue(g.net, g.tg, demand);
  CheckingSimulator sim(g, queue);
  decision::BayesianPolicy bayes;
  navigate::Navigator nav(g.net, g.tg, sim, bayes);
  const std::string &once = demand[0].id, &always = demand[1].id, &throws = demand[2].id;
  while (!queue.finished() && queue.time() < 20000) {
    queue.step();
    for (const std::string& name : queue.departed()) {
      sim.destination[name] = queue.position(name)->destination();
      nav.control(name);
    }
    if (queue.time() == 60) {
      sim.lies[once] = 1;
      sim.lies[always] = -1;
      sim.fails.insert(throws);
    }
    nav.update();
  }
  for (std::size_t i = 0; i < 3; ++i) REQUIRE(queue.trips()[i].arrived > 60);
  CHECK(sim.told[once] == 1);
  CHECK(sim.told[always] == 2);  // read twice, then released: never read again
  const auto released = nav.stats().released;
  CHECK(released[static_cast<std::size_t>(navigate::ReleaseCause::inconsistent)] == 1);
  CHECK(released[static_cast<std::size_t>(navigate::ReleaseCause::simulator)] == 1);
  CHECK(released[static_cast<std::size_t>(navigate::ReleaseCause::unroutable)] == 0);
  REQUIRE(nav.errors().size() == 2);
  for (const navigate::VehicleError& e : nav.errors()) {
    CHECK(e.time >= 60);
    if (e.vehicle == always) {
      CHECK(e.cause == navigate::ReleaseCause::inconsistent);
      CHECK(e.message.find("but at route index") != std::string::npos);
      REQUIRE(e.edges.size() == 2);  // where it is, and what the route index holds
      CHECK(g.net.edge_by_id.count(e.edges[0]) == 1);
      CHECK(e.edges[0] != e.edges[1]);
    } else {
      CHECK(e.vehicle == throws);
      CHECK(e.cause == navigate::ReleaseCause::simulator);
      CHECK(e.message.find(":J1_0") != std::string::npos);
    }
  }
  CHECK(nav.stats().vanished == 0);
  CHECK(nav.stats().arrived == 18);  // every vehicle but the two released
}

TEST_CASE("the same run gives the same decisions, twice and on 1 or 2 threads, coordinated") {
  const Grid g;
  const auto decisions = [&](std::size_t threads) {
    sim::QueueSimulator queue(g.net, g.tg, g.demand);
    decision::BayesianPolicy bayes;
    navigate::NavigatorOptions options;
    options.threads = threads;
    options.coordination.enabled = true;
    std::vector<std::string> log;
    navigate::Navigator nav(
        g.net, g.tg, queue, bayes, options, [&](const navigate::DecisionRecord& r) {
          std::string line = r.vehicle;
          line += ' ';
          line += std::to_string(r.time) + ' ' + std::to_string(r.decision.chosen) + ' ' +
                  std::to_string(r.decision.rationale.scores[r.decision.chosen].posterior);
          log.push_back(std::move(line));
        });
    std::size_t i = 0;
    while (!queue.finished() && queue.time() < 20000) {
      queue.step();
      for (const std::string& name : queue.departed()) {
        if (i++ % 2 == 0) nav.control(name);
      }
      nav.update();
    }
    return log;
  };
  const std::vector<std::string> first = decisions(1), second = decisions(1);
  const std::vector<std::string> two = decisions(2), again = decisions(2);
  CHECK(first.size() > 100);
  CHECK(first == second);
  CHECK(first == two);
  CHECK(two == again);
}

namespace {

// Decisions per vehicle on Ingolstadt21 (every third vehicle, 900 s of the queue simulator):
// how many were made on an edge with one way on, and how many repeated the vehicle's previous
// decision's observation interval and target.
struct JunctionCounts {
  std::size_t on_one_way = 0, repeats = 0, positions_read = 0;
  std::size_t before_short_edge = 0;  // decisions at one way on into a short edge (the exception)
  navigate::NavigatorStats stats;
  std::vector<std::string> log;  // vehicle, time and choice of every decision
};

// The queue simulator, counting the positions read.
struct CountingSimulator : sim::QueueSimulator {
  using QueueSimulator::QueueSimulator;
  std::optional<navigate::VehiclePosition> position(const std::string& v) const {
    ++reads;
    return QueueSimulator::position(v);
  }
  mutable std::size_t reads = 0;
};

JunctionCounts ingolstadt_decisions(bool redecide_unchanged, double max_speed_factor = 2) {
  const road::RoadNetwork net = io::read_sumo_net(
      testing::shared_path("data/resco/ingolstadt21/ingolstadt21.net.xml").string());
  const road::TurnGraph tg = road::build_turn_graph(net);
  const std::vector<io::Demand> demand = io::read_sumo_routes(
      testing::shared_path("data/resco/ingolstadt21/ingolstadt21.rou.xml").string(), net);
  CountingSimulator queue(net, tg, demand);
  decision::BayesianPolicy bayes;
  navigate::NavigatorOptions options;
  options.redecide_unchanged = redecide_unchanged;
  options.max_speed_factor = max_speed_factor;
  const double start = queue.time();
  JunctionCounts counts;
  std::map<std::string, std::pair<long, std::string>> last;  // interval and target, by vehicle
  navigate::Navigator nav(net, tg, queue, bayes, options, [&](const navigate::DecisionRecord& r) {
    const NodeId edge = tg.node_of(net, r.context.current_edge);
    // One way on, into an edge long enough to be decided on: the navigator must wait for it.
    const bool single = tg.graph.out_degree(edge) == 1;
    const bool long_next =
        single && net.edge_length(tg.edge[tg.graph.head(*tg.graph.out_arcs(edge).begin())]) >=
                      options.decision_distance;
    counts.on_one_way += single && long_next ? 1 : 0;
    counts.before_short_edge += single && !long_next ? 1 : 0;
    const long interval = static_cast<long>(std::floor((r.time - start) / options.interval));
    const auto [it, first] = last.try_emplace(r.vehicle, interval, r.context.target_edge);
    if (!first && it->second == std::pair(interval, r.context.target_edge)) ++counts.repeats;
    it->second = {interval, r.context.target_edge};
    counts.log.push_back(r.vehicle + " " + std::to_string(r.time) + " " +
                         std::to_string(r.decision.chosen));
  });
  std::size_t departed = 0;
  while (!queue.finished() && queue.time() < start + 900) {
    queue.step();
    for (const std::string& name : queue.departed()) {
      if (departed++ % 3 == 0) nav.control(name);
    }
    nav.update();
  }
  counts.stats = nav.stats();
  counts.positions_read = queue.reads;
  return counts;
}

}  // namespace

TEST_CASE("no decision where one way leads on, nor where nothing changed: Ingolstadt21") {
  const JunctionCounts lean = ingolstadt_decisions(false), every = ingolstadt_decisions(true);
  MESSAGE("decisions " << lean.stats.decisions << " (" << every.stats.decisions
                       << " redeciding unchanged), passed with one way on " << lean.stats.one_way_on
                       << ", unchanged " << lean.stats.unchanged);
  CHECK(lean.on_one_way == 0);
  CHECK(lean.before_short_edge > 0);  // one way on into a short edge is still decided
  CHECK(lean.repeats == 0);
  CHECK(lean.stats.decisions > 100);
  CHECK(lean.stats.one_way_on > 100);  // the net has them, and they were passed undecided
  CHECK(lean.stats.unchanged > 100);
  CHECK(every.on_one_way == 0);
  CHECK(every.repeats > 100);  // the option decides again where nothing changed
  CHECK(every.stats.unchanged == 0);
  CHECK(every.stats.decisions > lean.stats.decisions);
}

TEST_CASE("positions read only when a vehicle could have reached something: the same decisions") {
  const JunctionCounts lean = ingolstadt_decisions(false),
                       every_step = ingolstadt_decisions(false, 0);
  MESSAGE("positions read " << lean.positions_read
                            << " (every update: " << every_step.positions_read << ")");
  CHECK(lean.log.size() > 100);
  CHECK(lean.log == every_step.log);
  // Queued vehicles wait at their edge's end and are read every update; the others are not.
  CHECK(static_cast<double>(lean.positions_read) <
        0.95 * static_cast<double>(every_step.positions_read));
  CHECK(lean.stats.arrived == every_step.stats.arrived);
}

TEST_CASE("max_speed_factor must be finite and >= 0") {
  const Grid g;
  sim::QueueSimulator queue(g.net, g.tg, {});
  decision::BayesianPolicy bayes;
  for (const double bad : {-1.0, std::nan(""), static_cast<double>(INFINITY)}) {
    navigate::NavigatorOptions options;
    options.max_speed_factor = bad;
    CHECK_THROWS_WITH_AS(navigate::Navigator(g.net, g.tg, queue, bayes, options),
                         doctest::Contains("max_speed_factor"), InvalidArgument);
  }
}

namespace {

// The queue simulator, reporting a turn queue of `excess` seconds on one turn (none elsewhere).
struct TurnQueueSimulator : sim::QueueSimulator {
  using QueueSimulator::QueueSimulator;
  std::optional<double> observe_turn(ArcId turn) const {
    if (turn == queued) return excess;
    return std::nullopt;
  }
  ArcId queued = ArcId::invalid();
  double excess = 0;
};
static_assert(navigate::TurnObservingSimulator<TurnQueueSimulator>);
static_assert(!navigate::TurnObservingSimulator<sim::QueueSimulator>);

bool uses_turn(const decision::Candidate& c, const road::TurnGraph& tg, ArcId turn) {
  for (std::size_t i = 0; i + 1 < c.nodes.size(); ++i) {
    if (tg.graph.tail(turn) == c.nodes[i] && tg.graph.head(turn) == c.nodes[i + 1]) return true;
  }
  return false;
}

// Contested choices of a Grid 4x4 run (every third vehicle controlled): decisions offering one
// candidate through a turn and one avoiding it, by turn, how often the choice took it and how
// often the searches ranked a candidate through it first; the turn queue the navigator held for
// the queued turn at the end.
struct ContestedTurns {
  std::map<ArcId, std::size_t> offered, taken, ranked_first;
  double queue_held = -1;
};

ContestedTurns contested_turns(const Grid& g, ArcId queued, double excess) {
  TurnQueueSimulator queue(g.net, g.tg, g.demand);
  queue.queued = queued;
  queue.excess = excess;
  decision::BayesianPolicy bayes;
  ContestedTurns out;
  navigate::Navigator nav(g.net, g.tg, queue, bayes, {}, [&](const navigate::DecisionRecord& r) {
    const auto& candidates = r.context.candidates;
    for (std::uint32_t i = 0; i < g.tg.graph.num_arcs(); ++i) {
      const ArcId a(i);
      std::size_t through = 0;
      for (const auto& c : candidates) through += uses_turn(c, g.tg, a) ? 1 : 0;
      if (through == 0 || through == candidates.size()) continue;
      ++out.offered[a];
      if (uses_turn(candidates[r.decision.chosen], g.tg, a)) ++out.taken[a];
      if (uses_turn(candidates.front(), g.tg, a)) ++out.ranked_first[a];
    }
  });
  std::size_t i = 0;
  while (!queue.finished() && queue.time() < 20000) {
    queue.step();
    for (const std::string& name : queue.departed()) {
      if (i++ % 3 == 0) nav.control(name);
    }
    nav.update();
  }
  REQUIRE(queue.finished());
  if (queued.valid()) out.queue_held = nav.travel_times().turn_queue(queued);
  return out;
}

}  // namespace

TEST_CASE("a turn queue the simulator reports keeps contested choices off that turn") {
  const Grid g;
  // Without a queue: the turn most often taken where another candidate avoided it.
  const ContestedTurns free = contested_turns(g, ArcId::invalid(), 0);
  ArcId busiest = ArcId::invalid();
  for (const auto& [turn, taken] : free.taken) {
    if (!busiest.valid() || taken > free.taken.at(busiest)) busiest = turn;
  }
  REQUIRE(busiest.valid());
  MESSAGE("turn " << g.tg.sumo_id(g.net, g.tg.graph.tail(busiest)) << " -> "
                  << g.tg.sumo_id(g.net, g.tg.graph.head(busiest)) << ": taken "
                  << free.taken.at(busiest) << " of " << free.offered.at(busiest)
                  << " contested choices without a queue");
  CHECK(free.taken.at(busiest) >= 5);
  // Ten minutes of queue on it: no contested choice takes it any more.
  const ContestedTurns queued = contested_turns(g, busiest, 600);
  const auto offered = queued.offered.find(busiest);
  REQUIRE(offered != queued.offered.end());
  CHECK(offered->second >= 5);
  CHECK(queued.taken.count(busiest) == 0);
  // The searches see it too (their first path is the fastest on the metric), not only the
  // candidates' predicted times; and the navigator held the reported queue.
  CHECK(queued.ranked_first.count(busiest) == 0);
  CHECK(queued.queue_held == doctest::Approx(600.0));
}

}  // namespace test_navigator
