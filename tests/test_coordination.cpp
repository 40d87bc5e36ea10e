// Coordination, on a diamond net written here: the ledger's counts and queue delays worked out
// by hand; herding (50 vehicles, one origin and destination, leaving together: without coordination
// they all take one branch, with it they spread and arrive sooner, as the queue simulator
// measures); decisions identical for 1 and 2 threads; a vehicle whose destination its avoided
// edge cuts off gets an error naming it, and the others still arrive.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "dynroute/decision/policy.hpp"
#include "dynroute/io/sumo_net.hpp"
#include "dynroute/navigate/coordination.hpp"
#include "dynroute/navigate/navigator.hpp"
#include "dynroute/road/edge_attributes.hpp"
#include "dynroute/sim/queue_simulator.hpp"
#include "support/small_nets.hpp"

namespace test_coordination {

using namespace dynroute;

namespace {

struct Diamond {
  road::RoadNetwork net = io::parse_sumo_net(testing::diamond_net, "diamond.net.xml");
  road::TurnGraph tg = road::build_turn_graph(net);
  NodeId node(const char* edge) const { return tg.node_of(net, edge); }
  // `count` trips from "in" to `to`, all departing at 0.
  std::vector<io::Demand> trips(int count, const char* to = "out") const {
    std::vector<io::Demand> out;
    for (int i = 0; i < count; ++i) {
      io::Demand d;
      d.id = "v";
      d.id += std::to_string(i);
      d.from = net.edge("in");
      d.to = net.edge(to);
      out.push_back(d);
    }
    return out;
  }
};

struct HerdRun {
  std::map<std::string, std::string> branch;  // vehicle -> "n1" or "s1", the edge it drove
  std::vector<std::string> log;               // one line per decision
  // Steps at which the ledger held other than one entry per edge each vehicle has not left yet
  // (of those booked), and entries left at the end.
  std::size_t ledger_mismatches = 0, ledger_left = 0;
  double max_own_delay = 0;  // the largest coordination delay a lone vehicle saw
  double mean_travel_time = 0;
  std::size_t arrived = 0, decisions = 0;
};

template <class Policy>
HerdRun herd(const Diamond& g, Policy policy, bool coordination, std::size_t threads,
             int vehicles = 50) {
  sim::QueueSimulator sim(g.net, g.tg, g.trips(vehicles));
  navigate::NavigatorOptions options;
  options.coordination.enabled = coordination;
  options.threads = threads;
  HerdRun run;
  navigate::Navigator nav(
      g.net, g.tg, sim, policy, options, [&](const navigate::DecisionRecord& r) {
        std::string line = r.vehicle;
        line += ' ';
        line += std::to_string(r.time) + ' ' + std::to_string(r.decision.chosen);
        for (const auto& c : r.context.candidates) {
          line += ' ' + std::to_string(c.expected_time);
          run.max_own_delay = std::max(run.max_own_delay, c.coordination_delay);
        }
        run.log.push_back(std::move(line));
      });
  const NodeId n1 = g.node("n1"), s1 = g.node("s1");
  while (!sim.finished() && sim.time() < 3600) {
    sim.step();
    for (const std::string& name : sim.departed()) nav.control(name);
    nav.update();
    std::size_t ahead = 0;
    for (const auto& trip : sim.trips()) {
      const auto at = sim.position(trip.id);
      if (!at) continue;
      if (at->edge == n1 || at->edge == s1) run.branch[trip.id] = at->edge == n1 ? "n1" : "s1";
      // Booked from the edge after the one the route was set on; the edge a vehicle is on stays
      // booked until it leaves it.
      ahead += at->route.size() - std::max<std::size_t>(at->route_index, 1);
    }
    if (coordination && nav.ledger().total() != ahead) ++run.ledger_mismatches;
  }
  run.ledger_left = nav.ledger().total();
  for (const auto& trip : sim.trips()) {
    if (trip.arrived < 0) continue;
    ++run.arrived;
    run.mean_travel_time += trip.arrived - trip.depart;
  }
  run.mean_travel_time /= static_cast<double>(std::max<std::size_t>(1, run.arrived));
  run.decisions = nav.stats().decisions;
  return run;
}

std::size_t branches(const HerdRun& r) {
  std::set<std::string> used;
  for (const auto& [vehicle, edge] : r.branch) used.insert(edge);
  return used.size();
}

navigate::OccupancyLedger ledger_of(const Diamond& g, navigate::CoordinationOptions o = {}) {
  return navigate::OccupancyLedger(traffic::discharge_capacities(g.net, g.tg, o.discharge), o);
}

}  // namespace

TEST_CASE("the ledger counts booked entries per bucket, releases what is passed, notes entries") {
  const Diamond g;
  navigate::OccupancyLedger ledger = ledger_of(g);
  const std::vector<NodeId> route = {g.node("in"), g.node("n1"), g.node("n2"), g.node("out")};
  // Entries at 30 s (bucket 0), 59.9 s (0) and 61 s (1) of 60 s buckets.
  navigate::Booking a = ledger.book(route, std::vector<double>{30, 59.9, 61});
  navigate::Booking b = ledger.book(route, std::vector<double>{70, 130, 190});
  CHECK(ledger.total() == 0);  // booking alone counts nothing
  ledger.hold(a);
  ledger.hold(b);
  CHECK(ledger.total() == 6);
  CHECK(ledger.load(g.node("n1"), 0) == 1);
  CHECK(ledger.load(g.node("n1"), 1) == 1);
  CHECK(ledger.load(g.node("n2"), 0) == 1);
  CHECK(ledger.load(g.node("n2"), 2) == 1);
  CHECK(ledger.load(g.node("out"), 1) == 1);
  CHECK(ledger.load(g.node("out"), 3) == 1);
  CHECK(ledger.load(g.node("in"), 0) == 0);  // the edge a vehicle is on is not booked
  // a is now on n2: its n1 entry is behind it.
  ledger.pass(a, g.node("n2"));
  CHECK(ledger.load(g.node("n1"), 0) == 0);
  CHECK(ledger.load(g.node("n2"), 0) == 1);
  CHECK(ledger.total() == 5);
  ledger.pass(a, g.node("s1"));  // not on its route: nothing changes
  CHECK(ledger.total() == 5);
  ledger.drop(a);
  CHECK(ledger.total() == 3);
  CHECK_THROWS_AS(ledger.drop(a), InvalidArgument);
  ledger.hold(a);  // again: only what is not passed (n2, out)
  CHECK(ledger.total() == 5);
  CHECK(ledger.load(g.node("n1"), 0) == 0);
  CHECK_THROWS_AS(ledger.hold(a), InvalidArgument);
  CHECK_THROWS_AS(ledger.book(route, std::vector<double>{1, 2}), InvalidArgument);
  CHECK_THROWS_AS(ledger.book(route, std::vector<double>{1, NAN, 3}), InvalidArgument);

  // Entries noted as passed: b has not moved, a entered n1 and n2 (noted once, however often
  // pass() sees it on n2), the rest is untouched.
  CHECK(ledger.take_entries(g.node("n1")) == 1);
  CHECK(ledger.take_entries(g.node("n1")) == 0);  // taken
  ledger.pass(a, g.node("n2"));
  CHECK(ledger.take_entries(g.node("n2")) == 1);
  CHECK(ledger.take_entries(g.node("out")) == 0);
  ledger.pass(b, g.node("out"));  // b skipped to its last edge: n1, n2 and out entered
  CHECK(ledger.take_entries(g.node("n1")) == 1);
  CHECK(ledger.take_entries(g.node("n2")) == 1);
  CHECK(ledger.take_entries(g.node("out")) == 1);
  CHECK(ledger.total() == 3);  // a's n2 and out entries, b's out
}

TEST_CASE("the ledger prices a booking by the queue delay it adds, to itself and to the others") {
  const Diamond g;
  navigate::OccupancyLedger ledger = ledger_of(g);
  // n1: one lane at a priority junction, one vehicle per 2 s: K = 30 vehicles per 60 s bucket.
  // The incremental delay d(q) = 15 ((x - 1) + sqrt((x - 1)^2 + 4 x / 30)), x = q / 30.
  const NodeId n1 = g.node("n1");
  CHECK(ledger.queue_delay(n1, 30) == doctest::Approx(15 * std::sqrt(4.0 / 30)).epsilon(1e-12));
  CHECK(ledger.queue_delay(n1, 30) == doctest::Approx(5.477226).epsilon(1e-6));
  CHECK(ledger.queue_delay(n1, 60) == doctest::Approx(31.881943).epsilon(1e-6));
  CHECK(ledger.queue_delay(n1, 0) == doctest::Approx(0.0));
  // Far above capacity: a queue growing over the bucket, T (x - 1) / 2 = 30 s per unit of x.
  CHECK(ledger.queue_delay(n1, 3000) == doctest::Approx(30 * 99).epsilon(1e-3));
  const auto d = [](double q) {
    const double x = q / 30;
    return 15 * ((x - 1) + std::sqrt((x - 1) * (x - 1) + 4 * x / 30));
  };
  CHECK(ledger.delay(n1, 0) == 0);
  // 20 booked: one more waits d(21) - d(1) longer, and adds d(21) - d(20) to each of the 20.
  CHECK(ledger.delay(n1, 20) ==
        doctest::Approx(d(21) - d(1) + 20 * (d(21) - d(20))).epsilon(1e-12));
  // Without the others' share (externality 0) only its own wait counts.
  navigate::CoordinationOptions selfish;
  selfish.externality = 0;
  CHECK(ledger_of(g, selfish).delay(n1, 20) == doctest::Approx(d(21) - d(1)).epsilon(1e-12));
  // With 0.2 vehicles per second not booked (12 a bucket), 10 booked cost d(23) - d(13) and
  // 10 (d(23) - d(22)): more than on an empty edge.
  ledger.set_background(n1, 0.2);
  CHECK(ledger.delay(n1, 10) ==
        doctest::Approx(d(23) - d(13) + 10 * (d(23) - d(22))).epsilon(1e-12));
  CHECK(ledger.delay(n1, 10) > d(11) - d(1) + 10 * (d(11) - d(10)));
  CHECK_THROWS_WITH_AS(ledger.set_background(n1, -1), doctest::Contains("flow -1.0"),
                       InvalidArgument);
  CHECK_THROWS_WITH_AS(ledger.set_background(NodeId(), 1), doctest::Contains("node <invalid>"),
                       InvalidArgument);
  CHECK_THROWS_WITH_AS(ledger.set_background(n1, NAN), doctest::Contains("flow NaN"),
                       InvalidArgument);
  // 30 s buckets (K = 15) and half the externality: 0.2 vehicles per second are 6 a bucket, and
  // 10 booked cost d30(17) - d30(7) + 0.5 x 10 (d30(17) - d30(16)).
  navigate::CoordinationOptions short_half;
  short_half.bucket = 30;
  short_half.externality = 0.5;
  navigate::OccupancyLedger shorter = ledger_of(g, short_half);
  shorter.set_background(n1, 0.2);
  const auto d30 = [](double q) {
    const double x = q / 15;
    return 7.5 * ((x - 1) + std::sqrt((x - 1) * (x - 1) + 4 * x / 15));
  };
  CHECK(shorter.queue_delay(n1, 15) == doctest::Approx(7.5 * std::sqrt(4.0 / 15)).epsilon(1e-12));
  CHECK(shorter.delay(n1, 10) ==
        doctest::Approx(d30(17) - d30(7) + 0.5 * 10 * (d30(17) - d30(16))).epsilon(1e-12));
  // Peak over a window: one entry in bucket 1 (60-120 s), three in bucket 2.
  const std::vector<NodeId> route = {g.node("in"), n1, g.node("n2"), g.node("out")};
  navigate::Booking b = ledger.book(route, std::vector<double>{70, 130, 190});
  ledger.hold(b);
  CHECK(ledger.peak_delay(n1, 0, 59) == 0);
  CHECK(ledger.peak_delay(n1, 0, 60) == doctest::Approx(ledger.delay(n1, 1)));
  CHECK(ledger.delay_at(n1, 100) == doctest::Approx(ledger.delay(n1, 1)));
  std::vector<navigate::Booking> later;
  for (double t : {130.0, 140.0, 150.0})
    later.push_back(ledger.book(route, std::vector<double>{t, 190, 250}));
  for (navigate::Booking& c : later) ledger.hold(c);
  // The peak over buckets 1 and 2 is bucket 2's load (3), not their sum.
  CHECK(ledger.peak_delay(n1, 60, 179) == doctest::Approx(ledger.delay(n1, 3)));
  // "in" has two lanes, each used by a turn: twice n1's capacity.
  const NodeArray<double> capacity = traffic::discharge_capacities(g.net, g.tg);
  CHECK(capacity[n1] == doctest::Approx(0.5));
  CHECK(capacity[g.node("in")] == doctest::Approx(1.0));
  CHECK(capacity[g.node("out")] == doctest::Approx(0.5));  // the end of the net: all its lanes

  const auto with = [](auto set) {
    navigate::CoordinationOptions o;
    set(o);
    return o;
  };
  for (const navigate::CoordinationOptions& bad :
       {with([](auto& o) { o.bucket = 0; }), with([](auto& o) { o.lookahead = -1; }),
        with([](auto& o) { o.externality = -1; }),
        with([](auto& o) { o.externality = INFINITY; })}) {
    CHECK_THROWS_AS(ledger_of(g, bad), InvalidArgument);
  }
  navigate::CoordinationOptions slow;
  slow.discharge.discharge_headway = 0;  // checked where the capacities are worked out
  CHECK_THROWS_WITH_AS(ledger_of(g, slow), doctest::Contains("discharge_headway > 0"),
                       InvalidArgument);
  NodeArray<double> none = capacity;
  none[n1] = 0;
  CHECK_THROWS_WITH_AS(navigate::OccupancyLedger{none}, doctest::Contains("capacity 0"),
                       InvalidArgument);
}

TEST_CASE("herding: 50 vehicles from one origin to one destination spread with coordination") {
  const Diamond g;
  // argmin: without coordination every vehicle sees the same times and takes the same branch.
  const HerdRun off = herd(g, decision::ArgminPolicy{}, false, 1);
  const HerdRun on = herd(g, decision::ArgminPolicy{}, true, 1);
  std::size_t south = 0;
  for (const auto& [vehicle, edge] : on.branch) south += edge == "s1" ? 1 : 0;
  MESSAGE("on: " << south << " of 50 took the south branch");
  MESSAGE("off: " << branches(off) << " branch(es), mean travel time " << off.mean_travel_time
                  << " s; on: " << branches(on) << ", " << on.mean_travel_time << " s");
  REQUIRE(off.arrived == 50);
  REQUIRE(on.arrived == 50);
  CHECK(off.branch.size() == 50);
  CHECK(on.branch.size() == 50);
  CHECK(branches(off) == 1);
  CHECK(branches(on) == 2);
  CHECK(south >= 10);  // a real split, not one vehicle
  CHECK(south <= 40);
  CHECK(on.mean_travel_time < off.mean_travel_time);
  CHECK(on.decisions > 0);
  CHECK(on.ledger_mismatches == 0);  // booked as routes were set, released as edges were passed
  CHECK(on.ledger_left == 0);
}

TEST_CASE("a lone coordinated vehicle is not delayed by its own booking") {
  const Diamond g;
  const HerdRun alone = herd(g, decision::ArgminPolicy{}, true, 1, 1);
  REQUIRE(alone.decisions == 1);
  CHECK(alone.max_own_delay == 0);
  CHECK(alone.ledger_mismatches == 0);
}

TEST_CASE("a batch decides the same on 1 and 2 threads, run twice") {
  const Diamond g;
  const decision::BayesianPolicy bayes;
  const HerdRun one = herd(g, bayes, true, 1), two = herd(g, bayes, true, 2);
  const HerdRun again = herd(g, bayes, true, 2);
  REQUIRE(one.log.size() >= 40);  // the 50 vehicles reach J1 together: large batches
  CHECK(one.log == two.log);
  CHECK(two.log == again.log);
  CHECK(one.branch == two.branch);
}

TEST_CASE("a destination cut off by an avoided edge: an error for that vehicle, the others go on") {
  const Diamond g;
  std::vector<io::Demand> demand = g.trips(5);
  demand.push_back(g.trips(1, "end")[0]);
  demand.back().id = "cut-off";
  sim::QueueSimulator sim(g.net, g.tg, demand);
  decision::BayesianPolicy bayes;
  navigate::Navigator nav(g.net, g.tg, sim, bayes);
  while (!sim.finished() && sim.time() < 3600) {
    sim.step();
    for (const std::string& name : sim.departed()) {
      navigate::VehiclePreferences prefs;
      if (name == "cut-off") prefs.avoid = {g.node("spur")};
      nav.control(name, prefs);
    }
    nav.update();
  }
  REQUIRE(nav.errors().size() == 1);
  const navigate::VehicleError& e = nav.errors()[0];
  CHECK(e.vehicle == "cut-off");
  CHECK(e.message.find("'in'") != std::string::npos);
  CHECK(e.message.find("'end'") != std::string::npos);
  CHECK(e.message.find("avoiding 'spur'") != std::string::npos);
  CHECK(nav.stats().unroutable == 1);
  CHECK(nav.stats().arrived == 5);  // the others, still under control, arrived
  CHECK(sim.finished());
}

}  // namespace test_coordination
