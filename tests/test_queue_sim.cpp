// The queue simulator on a three-edge net written here, every time worked out by hand: free flow,
// a red light, the outflow of one lane, a full edge, set_route, observations.
#include <doctest/doctest.h>

#include <string>
#include <vector>

#include "dynroute/io/sumo_net.hpp"
#include "dynroute/sim/queue_simulator.hpp"

namespace test_queue_sim {

using namespace dynroute;

namespace {

// E0 (100 m at 10 m/s: 10 s) ends at the signal J1, then E1 (50 m: 5 s) or E2 (30 m: 3 s).
// J1's plan: E0 -> E1 (link 0) passes in [0, 30), E0 -> E2 (link 1) in [30, 60), every 60 s.
const std::string line_net = R"(<net version="1.9">
    <edge id="E0" from="J0" to="J1"><lane id="E0_0" index="0" speed="10" length="100"/></edge>
    <edge id="E1" from="J1" to="J2"><lane id="E1_0" index="0" speed="10" length="50"/></edge>
    <edge id="E2" from="J1" to="J3"><lane id="E2_0" index="0" speed="10" length="30"/></edge>
    <tlLogic id="J1" type="static" programID="0" offset="0">
        <phase duration="30" state="Gr"/>
        <phase duration="30" state="rG"/>
    </tlLogic>
    <junction id="J0" type="dead_end" x="0" y="0"/>
    <junction id="J1" type="traffic_light" x="100" y="0"/>
    <junction id="J2" type="dead_end" x="150" y="0"/>
    <junction id="J3" type="dead_end" x="100" y="30"/>
    <connection from="E0" to="E1" fromLane="0" toLane="0" tl="J1" linkIndex="0" dir="s" state="O"/>
    <connection from="E0" to="E2" fromLane="0" toLane="0" tl="J1" linkIndex="1" dir="l" state="O"/>
</net>)";

struct Line {
  road::RoadNetwork net = io::parse_sumo_net(line_net, "line.net.xml");
  road::TurnGraph tg = road::build_turn_graph(net);
  io::Demand trip(const std::string& id, double depart, const std::string& to = "E1") const {
    io::Demand d;
    d.id = id;
    d.depart = depart;
    d.from = net.edge("E0");
    d.to = net.edge(to);
    return d;
  }
};

std::string name(int i) {  // (appended: GCC 12 warns falsely on "v" + std::string)
  std::string id = "v";
  id += std::to_string(i);
  return id;
}

void run(sim::QueueSimulator& sim, double until) {
  while (!sim.finished() && sim.time() < until) sim.step();
}

}  // namespace

TEST_CASE("free flow, then a red light: arrival times worked out by hand") {
  const Line l;
  sim::QueueSimulator sim(l.net, l.tg, {l.trip("green", 0), l.trip("red", 25)});
  run(sim, 200);
  REQUIRE(sim.finished());
  const auto& t = sim.trips();
  CHECK(t[0].arrived == 15.0);  // 10 s on E0, green at 10, 5 s on E1
  CHECK(t[1].arrived == 65.0);  // at the stop line at 35, red until 60, then 5 s
  CHECK(t[0].free_flow_time == 15.0);
  CHECK(t[0].route_length == 150.0);
  CHECK(t[1].inserted == 25.0);
}

TEST_CASE("one lane lets one vehicle out every 2 s, first in first out") {
  const Line l;
  std::vector<io::Demand> five;
  for (int i = 0; i < 5; ++i) five.push_back(l.trip(name(i), 0));
  sim::QueueSimulator sim(l.net, l.tg, five);
  run(sim, 200);
  for (int i = 0; i < 5; ++i) {
    CAPTURE(i);
    CHECK(sim.trips()[static_cast<std::size_t>(i)].arrived == 15.0 + 2 * i);
  }
}

TEST_CASE("a full edge holds vehicles back: E2 holds 4, the fifth waits for room") {
  const Line l;
  // E2 (30 m, 1 lane) holds 4 vehicles (30 / 7.5); each stays 3 s on it after the signal.
  std::vector<io::Demand> many;
  for (int i = 0; i < 14; ++i) many.push_back(l.trip(name(i), 0, "E2"));
  sim::QueueSimulator sim(l.net, l.tg, many);
  run(sim, 300);
  REQUIRE(sim.finished());
  // E0 holds 13 (100 / 7.5): the 14th is inserted once the first has left, at 30 s (a step moves
  // vehicles first, then inserts).
  CHECK(sim.trips()[12].inserted == 0.0);
  CHECK(sim.trips()[13].inserted == 30.0);
  // The signal opens E0 -> E2 at 30 s; one vehicle per 2 s, 3 s on E2.
  CHECK(sim.trips()[0].arrived == 33.0);
  CHECK(sim.trips()[1].arrived == 35.0);
}

TEST_CASE("set_route takes a drivable route from the vehicle's edge, and nothing else") {
  const Line l;
  sim::QueueSimulator sim(l.net, l.tg, {l.trip("v", 0)});
  sim.step();
  REQUIRE(sim.departed() == std::vector<std::string>{"v"});
  const NodeId e0 = l.tg.node_of(l.net, "E0"), e1 = l.tg.node_of(l.net, "E1"),
               e2 = l.tg.node_of(l.net, "E2");
  const auto where = sim.position("v");
  REQUIRE(where.has_value());
  CHECK(where->edge == e0);
  CHECK(where->destination() == e1);
  CHECK(where->distance_left == doctest::Approx(90.0));          // 1 s of its 10 s driven
  CHECK_FALSE(sim.set_route("v", std::vector<NodeId>{e1}));      // not where it is
  CHECK_FALSE(sim.set_route("v", std::vector<NodeId>{e0, e0}));  // no such turn
  CHECK_FALSE(sim.set_route("nobody", std::vector<NodeId>{e0, e2}));
  CHECK(sim.position("v")->destination() == e1);  // unchanged
  CHECK(sim.set_route("v", std::vector<NodeId>{e0, e2}));
  CHECK(sim.position("v")->destination() == e2);
  run(sim, 200);
  CHECK(sim.trips()[0].arrived == 33.0);  // E0 -> E2 passes from 30 s, then 3 s
  CHECK(sim.trips()[0].reroutes == 1);
  CHECK_FALSE(sim.position("v").has_value());  // arrived: unknown to the simulator
  // At 33 s the E0 -> E1 link waits for the next cycle, 27 s; E0 -> E2 may pass now.
  for (ArcId a : l.tg.graph.out_arcs(e0)) {
    const auto wait = sim.signal_wait(a);
    REQUIRE(wait.has_value());
    CHECK(*wait == doctest::Approx(l.tg.graph.head(a) == e1 ? 60.0 - sim.time() : 0.0));
  }
}

TEST_CASE("observations close every 30 s: mean time of the vehicles that left, vehicles entered") {
  const Line l;
  sim::QueueSimulator sim(l.net, l.tg, {l.trip("a", 0), l.trip("b", 4)});
  const NodeId e0 = l.tg.node_of(l.net, "E0");
  while (sim.time() < 29) sim.step();
  CHECK(sim.observe(e0).travel_time == -1.0);  // no interval closed yet
  sim.step();                                  // the step to 30 s closes [0, 30)
  const traffic::EdgeObservation obs = sim.observe(e0);
  CHECK(obs.travel_time == doctest::Approx(10.0));  // both left E0 after exactly 10 s
  CHECK(obs.entered == 2.0);
  CHECK(obs.vehicles == 0.0);
  CHECK(obs.mean_speed == doctest::Approx(10.0));
  CHECK(sim.observe(l.tg.node_of(l.net, "E2")).travel_time == -1.0);  // nobody
}

}  // namespace test_queue_sim
