// traffic::TurnQueueEstimator on the signalised fork (tests/support/small_nets.hpp), against
// figures worked out by hand: E0's car lanes are 1 (straight on, link 0: 30 s green of 60) and 2
// (straight on, link 1: 30 s, and left, link 2: 15 s); lane 0 is a bus lane.
#include <doctest/doctest.h>

#include <cmath>
#include <string>

#include "dynroute/io/sumo_net.hpp"
#include "dynroute/traffic/capacity.hpp"
#include "dynroute/traffic/turn_queues.hpp"
#include "support/small_nets.hpp"

namespace turn_queues_test {

using namespace dynroute;

struct Net {
  road::RoadNetwork net = io::parse_sumo_net(testing::signal_net, "signal.net.xml");
  road::TurnGraph tg = road::build_turn_graph(net);
  NodeId edge(const char* id) const { return tg.node_of(net, id); }
  ArcId turn(const char* from, const char* to) const { return tg.turn(edge(from), edge(to)); }
};

// One interval of `steps` steps: lane 1 holds `lane1` halting vehicles in every other step, lane 2
// `lane2` in every step.
void feed(traffic::TurnQueueEstimator& q, const Net& n, int steps, double lane1, double lane2) {
  for (int s = 0; s < steps; ++s) {
    q.add_halting(n.edge("E0"), 1, s % 2 == 0 ? lane1 : 0);
    q.add_halting(n.edge("E0"), 2, lane2);
    q.end_step();
  }
  q.close_interval();
}

TEST_CASE("turn queues: only turn-specific edges are observed, over their car lanes") {
  const Net n;
  traffic::TurnQueueEstimator q(n.net, n.tg);
  CHECK(q.observed(n.edge("E0")));
  CHECK(q.car_lanes(n.edge("E0")) == 0b110u);  // not the bus lane
  CHECK_FALSE(q.observed(n.edge("E4")));       // one turn only
  CHECK_FALSE(q.observed(n.edge("E1")));
  CHECK(q.car_lanes(n.edge("E4")) == 0u);
  CHECK_FALSE(q.excess(n.turn("E0", "E2")).has_value());  // before the first interval closes
  CHECK_FALSE(q.excess(n.turn("E4", "E0")).has_value());
}

TEST_CASE("turn queues: discharge time over green share, turn lanes less all lanes") {
  const Net n;
  traffic::TurnQueueEstimator q(n.net, n.tg);
  // Lane 1: 4 halting in half of 10 steps, mean 2, green share 0.5: 2 * 2 / 0.5 = 8 s.
  // Lane 2: 3 halting throughout, green share (0.5 + 0.25) / 2: 3 * 2 / 0.375 = 16 s.
  feed(q, n, 10, 4, 3);
  const double lanes_mean = (8.0 + 16.0) / 2;
  REQUIRE(q.excess(n.turn("E0", "E1")).has_value());
  CHECK(*q.excess(n.turn("E0", "E1")) == doctest::Approx((8.0 + 16.0) / 2 - lanes_mean));
  CHECK(*q.excess(n.turn("E0", "E2")) == doctest::Approx(16.0 - lanes_mean));
  CHECK_FALSE(q.excess(n.turn("E4", "E0")).has_value());
  // The next interval starts from nothing: an empty one gives no excess anywhere ...
  feed(q, n, 5, 0, 0);
  CHECK(*q.excess(n.turn("E0", "E2")) == doctest::Approx(0.0));
  // ... and a shorter one is averaged over its own steps: lane 2 alone, 3 halting, 16 s.
  feed(q, n, 5, 0, 3);
  CHECK(*q.excess(n.turn("E0", "E2")) == doctest::Approx(16.0 - 16.0 / 2));
}

TEST_CASE("turn queues: the options change the discharge time") {
  const Net n;
  traffic::TurnQueueEstimator q(n.net, n.tg, {.discharge_headway = 3.0, .min_green_share = 0.6});
  // Both lanes' shares (0.5, 0.375) are raised to 0.6: lane 2 alone, 3 halting: 3 * 3 / 0.6.
  feed(q, n, 4, 0, 3);
  CHECK(*q.excess(n.turn("E0", "E2")) == doctest::Approx(15.0 - 15.0 / 2));
}

TEST_CASE("turn queues: bad input names the value") {
  const Net n;
  traffic::TurnQueueEstimator q(n.net, n.tg);
  CHECK_THROWS_WITH_AS(q.add_halting(n.edge("E4"), 0, 1),
                       doctest::Contains("need a car lane of an observed edge"), InvalidArgument);
  CHECK_THROWS_AS(q.add_halting(n.edge("E0"), 0, 1), InvalidArgument);  // the bus lane
  CHECK_THROWS_AS(q.add_halting(n.edge("E0"), 64, 1), InvalidArgument);
  CHECK_THROWS_WITH_AS(q.add_halting(n.edge("E0"), 1, -1), doctest::Contains("-1.0"),
                       InvalidArgument);
  CHECK_THROWS_WITH_AS(q.add_halting(n.edge("E0"), 1, std::nan("")), doctest::Contains("NaN"),
                       InvalidArgument);
  CHECK_THROWS_AS(q.add_halting(NodeId::invalid(), 1, 1), InvalidArgument);
  CHECK_THROWS_AS(q.add_halting(n.edge("E0"), 1, INFINITY), InvalidArgument);
  CHECK_THROWS_WITH_AS(traffic::TurnQueueEstimator(n.net, n.tg, {.discharge_headway = 0}),
                       doctest::Contains("discharge_headway > 0 (got 0.0"), InvalidArgument);
  CHECK_THROWS_AS(traffic::TurnQueueEstimator(n.net, n.tg, {.min_green_share = 1.5}),
                  InvalidArgument);
}

TEST_CASE("discharge capacities: car lanes' green shares over the headway") {
  const Net n;
  // E0: lane 1 green 30 of 60 s, lane 2 shared by 30 s and 15 s turns (0.375), the bus lane
  // not counted: (0.5 + 0.375) / 2 s.
  const NodeArray<double> capacity = traffic::discharge_capacities(n.net, n.tg);
  CHECK(capacity[n.edge("E0")] == doctest::Approx(0.4375));
  CHECK(capacity[n.edge("E4")] == doctest::Approx(0.5));  // one lane, no signal
  CHECK(capacity[n.edge("E1")] == doctest::Approx(0.5));  // a dead end: its one lane
  const ArcArray<std::uint64_t> lanes = road::turn_lanes(n.net, n.tg);
  const traffic::DischargeOptions o;
  CHECK(traffic::lane_green_share(n.net, n.tg, lanes, n.edge("E0"), 2, o) ==
        doctest::Approx(0.375));
  CHECK(traffic::lane_green_share(n.net, n.tg, lanes, n.edge("E0"), 0, o) == 1.0);  // no turn
  CHECK(traffic::turn_green_share(n.net, n.tg, n.turn("E0", "E2")) == doctest::Approx(0.25));
  CHECK(traffic::turn_green_share(n.net, n.tg, n.turn("E4", "E0")) == 1.0);
  // A longer headway and a floor on the share: lane 2's 0.375 becomes 0.6, lane 1's 0.5 too.
  const NodeArray<double> floored = traffic::discharge_capacities(
      n.net, n.tg, {.discharge_headway = 3.0, .min_green_share = 0.6});
  CHECK(floored[n.edge("E0")] == doctest::Approx(1.2 / 3.0));
  // The floor applies to a lane's mean share, not to each turn's: lane 2's 0.375 becomes 0.4
  // (not the mean of 0.5 and 0.4).
  const NodeArray<double> floor4 =
      traffic::discharge_capacities(n.net, n.tg, {.min_green_share = 0.4});
  CHECK(floor4[n.edge("E0")] == doctest::Approx((0.5 + 0.4) / 2));
  // A dead end discharges all its lanes: two here.
  const road::RoadNetwork two = io::parse_sumo_net(R"(<net version="1.9">
    <edge id="a" from="J0" to="J1"><lane id="a_0" index="0" speed="10" length="50"/></edge>
    <edge id="b" from="J1" to="J2"><lane id="b_0" index="0" speed="10" length="50"/>
                                    <lane id="b_1" index="1" speed="10" length="50"/></edge>
    <junction id="J0" type="dead_end" x="0" y="0"/>
    <junction id="J1" type="priority" x="50" y="0"/>
    <junction id="J2" type="dead_end" x="100" y="0"/>
    <connection from="a" to="b" fromLane="0" toLane="0" dir="s" state="M"/>
</net>)",
                                                   "two.net.xml");
  const road::TurnGraph two_tg = road::build_turn_graph(two);
  const NodeArray<double> ends = traffic::discharge_capacities(two, two_tg);
  CHECK(ends[two_tg.node_of(two, "b")] == doctest::Approx(1.0));
  CHECK(ends[two_tg.node_of(two, "a")] == doctest::Approx(0.5));
  CHECK_THROWS_WITH_AS(traffic::discharge_capacities(n.net, n.tg, {.min_green_share = 0}),
                       doctest::Contains("discharge_capacities: need"), InvalidArgument);
}

}  // namespace turn_queues_test
