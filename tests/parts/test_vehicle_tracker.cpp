// navigate::VehicleTracker on the diamond (tests/support/small_nets.hpp): "in" (300 m) reaches J1,
// then north n1, n2 (400 m) or south s1, s2 (410 m) to "out"; a spur (50 m) leads to "end".
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <string>
#include <vector>

#include "dynroute/io/sumo_net.hpp"
#include "dynroute/navigate/coordinator.hpp"
#include "dynroute/navigate/vehicle_tracker.hpp"
#include "support/small_nets.hpp"

namespace vehicle_tracker_test {

using namespace dynroute;

using Readiness = navigate::Readiness;

struct Diamond {
  road::RoadNetwork net = io::parse_sumo_net(testing::diamond_net, "diamond.net.xml");
  road::TurnGraph tg = road::build_turn_graph(net);
  traffic::TravelTimeModel free_flow{net, tg};
  navigate::NavigatorOptions options;
  navigate::RouteTiming timing{net, tg, free_flow, options.signal_lookahead};
  navigate::Coordinator coordinator{net, tg, options.coordination};
  navigate::VehicleTracker tracker{net, tg, options, free_flow, coordinator};
  NodeId operator[](const char* edge) const { return tg.node_of(net, edge); }
  std::vector<NodeId> route(std::initializer_list<const char*> edges) const {
    std::vector<NodeId> out;
    for (const char* e : edges) out.push_back((*this)[e]);
    return out;
  }
  navigate::VehiclePosition at(const char* edge, double left, std::vector<NodeId> r) const {
    navigate::VehiclePosition p;
    p.edge = (*this)[edge];
    p.distance_left = left;
    p.route = std::move(r);
    p.route_index = static_cast<std::size_t>(std::find(p.route.begin(), p.route.end(), p.edge) -
                                             p.route.begin());
    return p;
  }
};

TEST_CASE("vehicle tracker: control, sweep, finish") {
  Diamond d;
  navigate::TrackedVehicle& a = d.tracker.control("a", {});
  d.tracker.control("b", {});
  CHECK_THROWS_WITH_AS(d.tracker.control("a", {}), doctest::Contains("'a' is controlled already"),
                       InvalidArgument);
  REQUIRE(d.tracker.sweep().size() == 2);
  CHECK(*d.tracker.sweep()[0].first == "a");
  CHECK(d.tracker.find("a") == &a);
  CHECK(d.tracker.find("nobody") == nullptr);
  a.plan = d.route({"in", "n1"});
  d.tracker.finish(a);
  CHECK(a.finished);
  CHECK(a.plan.empty());
  CHECK(d.tracker.find("a") == nullptr);
  d.tracker.erase_finished();
  REQUIRE(d.tracker.sweep().size() == 1);
  CHECK(*d.tracker.sweep()[0].first == "b");
  CHECK_THROWS_AS(d.tracker.control("a", {}), InvalidArgument);  // the name stays known
}

TEST_CASE("vehicle tracker: finishing a vehicle withdraws its booking") {
  Diamond d;
  navigate::CoordinationOptions on;
  on.enabled = true;
  const auto coordinator = navigate::make_coordinator(d.net, d.tg, on, d.timing);
  navigate::VehicleTracker tracker(d.net, d.tg, d.options, d.free_flow, *coordinator);
  navigate::TrackedVehicle& v = tracker.control("v", {});
  v.plan = d.route({"in", "n1", "n2", "out"});
  coordinator->book(v.booking, v.plan, 0);
  REQUIRE(coordinator->ledger().total() == 3);
  tracker.finish(v);
  CHECK(coordinator->ledger().total() == 0);
}

TEST_CASE("vehicle tracker: positions the simulator reports are checked") {
  Diamond d;
  const auto route = d.route({"in", "n1", "n2", "out"});
  CHECK_NOTHROW(d.tracker.check("v", d.at("n1", 10, route)));
  navigate::VehiclePosition p = d.at("n1", 10, route);
  p.edge = NodeId(999);
  CHECK_THROWS_WITH_AS(d.tracker.check("v", p), doctest::Contains("vehicle 'v' on edge 999"),
                       InvalidArgument);
  p = d.at("n1", 10, route);
  p.route_index = 7;
  CHECK_THROWS_WITH_AS(d.tracker.check("v", p),
                       doctest::Contains("at route index 7 of a route of 4 edges"),
                       InvalidArgument);
  p = d.at("n1", 10, route);
  p.route_index = 2;
  CHECK_THROWS_WITH_AS(d.tracker.check("v", p), doctest::Contains("but at route index 2"),
                       InvalidArgument);
  const auto fault = d.tracker.fault("v", p);  // the same fault, as data: the edges by SUMO id
  REQUIRE(fault.has_value());
  CHECK(fault->cause == navigate::ReleaseCause::inconsistent);
  CHECK(fault->edges == std::vector<std::string>{"n1", "n2"});
  CHECK_FALSE(d.tracker.fault("v", d.at("n1", 10, route)).has_value());
  p = d.at("n1", -1, route);
  CHECK_THROWS_WITH_AS(d.tracker.check("v", p), doctest::Contains("distance_left -1"),
                       InvalidArgument);
  p = d.at("n1", std::nan(""), route);
  CHECK_THROWS_WITH_AS(d.tracker.check("v", p), doctest::Contains("distance_left NaN"),
                       InvalidArgument);
  p = d.at("n1", 10, route);
  p.route.push_back(NodeId::invalid());
  CHECK_THROWS_WITH_AS(d.tracker.check("v", p), doctest::Contains("with route edge <invalid>"),
                       InvalidArgument);
  p = d.at("n1", INFINITY, route);
  CHECK_THROWS_AS(d.tracker.check("v", p), InvalidArgument);
  p = d.at("n1", 10, route);
  p.route.push_back(NodeId(999));
  CHECK_THROWS_WITH_AS(d.tracker.check("v", p), doctest::Contains("with route edge 999"),
                       InvalidArgument);
  p = d.at("n1", 10, route);
  p.edge = NodeId::invalid();  // inside a junction
  CHECK_NOTHROW(d.tracker.check("v", p));
}

TEST_CASE("vehicle tracker: plans through mandatory edges, around avoided ones") {
  Diamond d;
  navigate::TrackedVehicle& v = d.tracker.control("v", {});
  CHECK(d.tracker.plan_from(d["in"], v, d["out"]) == d.route({"in", "n1", "n2", "out"}));
  navigate::TrackedVehicle& south =
      d.tracker.control("south", {.mandatory = {d["s2"]}, .avoid = {}});
  CHECK(d.tracker.plan_from(d["in"], south, d["out"]) == d.route({"in", "s1", "s2", "out"}));
  navigate::TrackedVehicle& cut =
      d.tracker.control("cut", {.mandatory = {}, .avoid = {d["n1"], d["s1"]}});
  CHECK_FALSE(d.tracker.plan_from(d["in"], cut, d["out"]).has_value());
  CHECK(d.tracker.describe(cut, d["in"], d["out"]) ==
        "no route from edge 'in' to 'out' avoiding 'n1', 's1'");
  d.tracker.fail("cut", cut, 12, {d["in"], d["out"]}, "its own route");
  REQUIRE(d.tracker.errors().size() == 1);
  CHECK(d.tracker.errors()[0].time == 12);
  CHECK(d.tracker.errors()[0].message ==
        "no route from edge 'in' to 'out' avoiding 'n1', 's1': it keeps its own route");
  CHECK(d.tracker.errors()[0].cause == navigate::ReleaseCause::unroutable);
  CHECK(d.tracker.errors()[0].edges == std::vector<std::string>{"in", "out"});
  CHECK(d.tracker.released()[static_cast<std::size_t>(navigate::ReleaseCause::unroutable)] == 1);
  CHECK(cut.finished);
}

TEST_CASE("vehicle tracker: readiness at a junction, and the poll schedule") {
  Diamond d;
  navigate::TrackedVehicle& v = d.tracker.control("v", {});
  v.plan = d.route({"in", "n1", "n2", "out"});
  const navigate::Clock clock{.now = 100, .step = 1, .observations = 4};
  auto r = d.tracker.readiness(v, d.at("in", 200, v.plan), clock);
  CHECK(r.readiness == Readiness::not_yet);
  const double fastest = 2 * 13.9;  // max_speed_factor times the limit
  CHECK(v.poll_at == doctest::Approx(100 + (200 - 60) / fastest - 1));
  r = d.tracker.readiness(v, d.at("in", 50, v.plan), clock);
  CHECK(r.readiness == Readiness::due);
  CHECK(r.target == d["out"]);
  CHECK(v.decided == d["in"]);
  CHECK(v.poll_at == doctest::Approx(100 + 50 / fastest - 1));  // only the edge's end is left
  CHECK(d.tracker.readiness(v, d.at("in", 40, v.plan), clock).readiness == Readiness::not_yet);
  // n1's one way on, n2, is longer than the decision distance.
  CHECK(d.tracker.readiness(v, d.at("n1", 50, v.plan), clock).readiness == Readiness::one_way_on);
  // Nothing is decided on the last edge.
  CHECK(d.tracker.readiness(v, d.at("out", 50, v.plan), clock).readiness == Readiness::not_yet);
}

TEST_CASE("vehicle tracker: unchanged observations and target, a short single way on") {
  Diamond d;
  navigate::TrackedVehicle& v = d.tracker.control("v", {});
  v.plan = d.route({"in", "n1", "n2", "out"});
  v.decided_in = 4;
  v.decided_target = d["out"];
  const navigate::Clock same{.now = 100, .step = 1, .observations = 4};
  CHECK(d.tracker.readiness(v, d.at("in", 50, v.plan), same).readiness == Readiness::unchanged);
  v.decided = {};
  v.decided_target = d["n2"];  // same observations, another target: it decides
  CHECK(d.tracker.readiness(v, d.at("in", 50, v.plan), same).readiness == Readiness::due);
  v.decided = {};
  v.decided_target = d["out"];
  d.options.redecide_unchanged = true;
  CHECK(d.tracker.readiness(v, d.at("in", 50, v.plan), same).readiness == Readiness::due);
  d.options.redecide_unchanged = false;
  v.decided = {};
  const navigate::Clock next{.now = 100, .step = 1, .observations = 5};
  CHECK(d.tracker.readiness(v, d.at("in", 50, v.plan), next).readiness == Readiness::due);
  // Avoided edges leave "in" one way on (s1, 210 m): nothing to choose.
  navigate::TrackedVehicle& a =
      d.tracker.control("a", {.mandatory = {}, .avoid = {d["n1"], d["spur"]}});
  a.plan = d.route({"in", "s1", "s2", "out"});
  CHECK(d.tracker.readiness(a, d.at("in", 50, a.plan), next).readiness == Readiness::one_way_on);
  // The spur's one way on, "end", is 50 m: it could be crossed between two reads.
  navigate::TrackedVehicle& w = d.tracker.control("w", {});
  w.plan = d.route({"in", "spur", "end"});
  CHECK(d.tracker.readiness(w, d.at("spur", 30, w.plan), next).readiness == Readiness::due);
}

TEST_CASE("vehicle tracker: targets at the horizon, mandatory edges in order, splicing") {
  Diamond d;
  d.options.horizon = 20;  // s of free-flow driving: n1 takes 14.4 s, n1 and n2 28.8 s
  navigate::TrackedVehicle& v =
      d.tracker.control("v", {.mandatory = {d["s1"], d["out"]}, .avoid = {}});
  v.plan = d.route({"in", "s1", "s2", "out"});
  const auto at_in = d.at("in", 50, v.plan);
  CHECK(d.tracker.critical_segment(at_in, v) == d["s1"]);
  CHECK(d.tracker.target_of(at_in, v) == d["s1"]);  // the critical segment comes first
  navigate::VehicleTracker::note_mandatory(v, d["s1"]);
  CHECK(v.passed == 1);
  navigate::VehicleTracker::note_mandatory(v, d["n1"]);  // not the next mandatory edge
  CHECK(v.passed == 1);
  // Without mandatory edges the horizon picks the target: n1 (14.4 s) is short of 20 s, n2 not.
  navigate::TrackedVehicle& h = d.tracker.control("h", {});
  h.plan = d.route({"in", "n1", "n2", "out"});
  CHECK(d.tracker.target_of(d.at("in", 50, h.plan), h) == d["n2"]);
  const auto at_s1 = d.at("s1", 50, v.plan);
  CHECK(d.tracker.target_of(at_s1, v) == d["out"]);
  d.options.horizon = 0;
  CHECK(d.tracker.target_of(at_s1, v) == d["out"]);
  // Splicing a chosen way to a target on the plan keeps the plan beyond it ...
  navigate::TrackedVehicle& w = d.tracker.control("w", {});
  w.plan = d.route({"in", "n1", "n2", "out"});
  const auto at = d.at("in", 50, w.plan);
  CHECK(d.tracker.splice(d.route({"in", "n1", "n2"}), w, at, d["n2"]) == w.plan);
  // ... and to one off the plan routes on from it.
  CHECK(d.tracker.splice(d.route({"in", "s1", "s2"}), w, at, d["s2"]) ==
        d.route({"in", "s1", "s2", "out"}));
  CHECK(d.tracker.splice(d.route({"in", "s1", "s2", "out"}), w, at, d["out"]) ==
        d.route({"in", "s1", "s2", "out"}));
}

}  // namespace vehicle_tracker_test
