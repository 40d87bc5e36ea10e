// navigate::TrafficState over a scripted simulator on the fork (tests/support/small_nets.hpp):
// when it observes, what it hands on, its clock checks.
#include <doctest/doctest.h>

#include <cmath>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "dynroute/io/sumo_net.hpp"
#include "dynroute/navigate/traffic_state.hpp"
#include "support/small_nets.hpp"

namespace traffic_state_test {

using namespace dynroute;

struct Net {
  road::RoadNetwork net = io::parse_sumo_net(testing::fork_net, "fork.net.xml");
  road::TurnGraph tg = road::build_turn_graph(net);
};

// A clock and an observation per edge: every edge drives at 5 m/s with 2 vehicles entering.
struct ScriptedSim {
  double now = 0;
  mutable int edge_reads = 0;
  double time() const { return now; }
  double step_length() const { return 1; }
  std::vector<std::string> departed() const { return {}; }
  std::vector<std::string> arrived() const { return {}; }
  std::vector<std::string> vanished() const { return {}; }
  std::optional<navigate::VehiclePosition> position(const std::string&) const { return {}; }
  traffic::EdgeObservation observe(NodeId) const {
    ++edge_reads;
    return {.mean_speed = 5, .vehicles = 1, .travel_time = -1, .entered = 2};
  }
  std::optional<double> signal_wait(ArcId) const { return {}; }
  bool set_route(const std::string&, std::span<const NodeId>) { return false; }
};
static_assert(navigate::TrafficSimulator<ScriptedSim>);

// The same, telling each turn's queue: 12 s everywhere.
struct TurnSim : ScriptedSim {
  mutable int turn_reads = 0;
  std::optional<double> observe_turn(ArcId) const {
    ++turn_reads;
    return 12.0;
  }
};
static_assert(navigate::TurnObservingSimulator<TurnSim>);

TEST_CASE("traffic state: observes once an interval has passed, every edge, handed on") {
  const Net n;
  ScriptedSim sim;
  navigate::TrafficState state(n.net, n.tg, 30, 0);
  std::vector<NodeId> handed;
  const auto on_edge = [&](NodeId v, const traffic::EdgeObservation& obs) {
    CHECK(obs.entered == 2);
    handed.push_back(v);
  };
  const NodeId e1 = n.tg.node_of(n.net, "E1");
  const double free_flow = state.current().edge_time(e1);
  sim.now = 29;
  CHECK_FALSE(state.update(sim, on_edge));
  CHECK(sim.edge_reads == 0);
  CHECK(state.observations() == 1);
  sim.now = 30;
  CHECK(state.update(sim, on_edge));
  CHECK(static_cast<std::size_t>(sim.edge_reads) == n.tg.graph.num_nodes());
  CHECK(handed.size() == n.tg.graph.num_nodes());
  CHECK(state.observations() == 2);
  CHECK(state.current().edge_time(e1) > free_flow);  // 5 m/s is below E1's 10 m/s limit
  CHECK(state.free_flow().edge_time(e1) == doctest::Approx(free_flow));  // the plans' metric
  // A clock that jumps 95 s: one observation, the next one due at 120 s.
  sim.now = 95;
  CHECK(state.update(sim, on_edge));
  CHECK(state.observations() == 3);
  CHECK(state.since_observation(100) == doctest::Approx(10));
  sim.now = 119;
  CHECK_FALSE(state.update(sim, on_edge));
  sim.now = 120;
  CHECK(state.update(sim, on_edge));
}

TEST_CASE("traffic state: the first observation is an interval after the start") {
  const Net n;
  ScriptedSim sim;
  navigate::TrafficState state(n.net, n.tg, 30, 100);
  const auto ignore = [](NodeId, const traffic::EdgeObservation&) {};
  sim.now = 129;
  CHECK_FALSE(state.update(sim, ignore));
  CHECK_NOTHROW(state.update(sim, ignore));  // the same time twice is fine
  sim.now = 130;
  CHECK(state.update(sim, ignore));
  CHECK(state.since_observation(135) == doctest::Approx(5));
}

TEST_CASE("traffic state: turn queues from a simulator that observes turns") {
  const Net n;
  TurnSim sim;
  navigate::TrafficState state(n.net, n.tg, 10, 0);
  const ArcId left = n.tg.turn(n.tg.node_of(n.net, "E0"), n.tg.node_of(n.net, "E2"));
  CHECK(state.current().turn_queue(left) == 0);
  sim.now = 10;
  state.update(sim, [](NodeId, const traffic::EdgeObservation&) {});
  CHECK(static_cast<std::size_t>(sim.turn_reads) == n.tg.graph.num_arcs());
  CHECK(state.current().turn_queue(left) > 0);
}

TEST_CASE("traffic state: a clock that goes back or is NaN names both times") {
  const Net n;
  ScriptedSim sim;
  navigate::TrafficState state(n.net, n.tg, 30, 0);
  const auto ignore = [](NodeId, const traffic::EdgeObservation&) {};
  sim.now = 50;
  state.update(sim, ignore);
  sim.now = 40;
  CHECK_THROWS_WITH_AS(state.update(sim, ignore),
                       doctest::Contains("time 40.000000 s is before the previous update's 50"),
                       InvalidArgument);
  sim.now = std::nan("");
  CHECK_THROWS_WITH_AS(state.update(sim, ignore), doctest::Contains("NaN"), InvalidArgument);
}

}  // namespace traffic_state_test
