// navigate::RouteTiming on the signalised fork (tests/support/small_nets.hpp): J1's plan gives E0's
// straight-on links green from 0 to 30 s of each 60 s cycle, red from 30 to 60 s.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "dynroute/io/sumo_net.hpp"
#include "dynroute/navigate/options.hpp"
#include "dynroute/navigate/route_timing.hpp"
#include "support/small_nets.hpp"

namespace route_timing_test {

using namespace dynroute;

struct Net {
  road::RoadNetwork net = io::parse_sumo_net(testing::signal_net, "signal.net.xml");
  road::TurnGraph tg = road::build_turn_graph(net);
  traffic::TravelTimeModel times{net, tg};
  NodeId edge(const char* id) const { return tg.node_of(net, id); }
  ArcId turn(const char* from, const char* to) const { return tg.turn(edge(from), edge(to)); }
  // The turn's time without its edge and its signal wait.
  double junction(const char* from, const char* to) const {
    const ArcId a = turn(from, to);
    return times(a) - times.edge_time(edge(to)) - times.signal_wait(a);
  }
};

TEST_CASE("route timing: a signal within the lookahead waits as its plan says at the arrival") {
  const Net n;
  const navigate::RouteTiming timing(n.net, n.tg, n.times, 90);
  const std::vector<NodeId> route = {n.edge("E4"), n.edge("E0"), n.edge("E1")};
  // Leave E4 so as to reach the end of E0 at 35 s, 5 s into the red: 25 s to wait.
  const double start = 35 - n.times.edge_time(n.edge("E0")) - n.junction("E4", "E0");
  const navigate::Timeline t = timing.timeline(route, start);
  REQUIRE(t.waits.size() == 2);
  REQUIRE(t.entries.size() == 2);
  CHECK(t.waits[0] == 0);  // E4 -> E0 has no signal
  CHECK(t.entries[0] == doctest::Approx(start + n.junction("E4", "E0")));
  CHECK(t.waits[1] == doctest::Approx(25));
  CHECK(t.entries[1] == doctest::Approx(35 + n.junction("E0", "E1") + 25));
  // The lookahead counts from the start, not from 0: 100 cycles later the same wait.
  const navigate::Timeline later = timing.timeline(route, start + 6000);
  CHECK(later.waits[1] == doctest::Approx(25));
  // Arriving in the green: no wait.
  const navigate::Timeline green = timing.timeline(route, start - 20);
  CHECK(green.waits[1] == doctest::Approx(0));
}

TEST_CASE("route timing: beyond the lookahead, the expected red wait r^2 / 2C") {
  const Net n;
  const navigate::RouteTiming timing(n.net, n.tg, n.times, 0);
  const std::vector<NodeId> route = {n.edge("E4"), n.edge("E0"), n.edge("E1")};
  const navigate::Timeline t = timing.timeline(route, 0);
  CHECK(t.waits[1] == doctest::Approx(30.0 * 30.0 / (2 * 60)));
  CHECK(n.times.signal_wait(n.turn("E0", "E1")) == doctest::Approx(7.5));
}

TEST_CASE("route timing: time to the edge's end and along a route") {
  const Net n;
  const navigate::RouteTiming timing(n.net, n.tg, n.times, 90);
  navigate::VehiclePosition at;
  at.edge = n.edge("E0");
  at.distance_left = 50;
  CHECK(timing.seconds_to_edge_end(at) == doctest::Approx(5));  // 10 m/s free flow
  const std::vector<NodeId> route = {n.edge("E4"), n.edge("E0"), n.edge("E2")};
  CHECK(timing.route_time(route) ==
        doctest::Approx(n.times(n.turn("E4", "E0")) + n.times(n.turn("E0", "E2"))));
  CHECK(timing.route_time(std::vector<NodeId>{n.edge("E0")}) == 0);
}

TEST_CASE("route timing: a route with a missing turn names both edges") {
  const Net n;
  const navigate::RouteTiming timing(n.net, n.tg, n.times, 90);
  const std::vector<NodeId> bad = {n.edge("E4"), n.edge("E1")};
  CHECK_THROWS_WITH_AS(timing.timeline(bad, 0),
                       doctest::Contains("no turn from edge 'E4' to edge 'E1'"), InvalidArgument);
}

TEST_CASE("route timing: with a spread, the mean wait of arrivals around the forecast") {
  const Net n;
  const std::vector<NodeId> route = {n.edge("E4"), n.edge("E0"), n.edge("E1")};
  // Reach the end of E0 at 29 s, 1 s before the red: no wait at the forecast arrival.
  const double start = 29 - n.times.edge_time(n.edge("E0")) - n.junction("E4", "E0");
  const double ahead = 29 - start;
  CHECK(navigate::RouteTiming(n.net, n.tg, n.times, 90).timeline(route, start).waits[1] ==
        doctest::Approx(0));
  // Spread +- 4 s: arrivals at 25, 27, 29, 31 and 33 s wait 0, 0, 0, 29 and 27 s.
  const navigate::RouteTiming spread(n.net, n.tg, n.times, 90, 4 / ahead);
  const navigate::Timeline t = spread.timeline(route, start);
  CHECK(t.waits[0] == 0);  // no signal, whatever the spread
  CHECK(t.waits[1] == doctest::Approx((29.0 + 27.0) / 5));
  CHECK(t.entries[1] == doctest::Approx(29 + n.junction("E0", "E1") + t.waits[1]));
  CHECK(spread.spread_wait(n.turn("E0", "E1"), 29, 4) == doctest::Approx(t.waits[1]));
  // Deep in the red the spread changes nothing: 31 to 39 s wait 29 down to 21 s, 25 on average.
  CHECK(spread.spread_wait(n.turn("E0", "E1"), 35, 4) == doctest::Approx(25));
  // Beyond the lookahead the expected red wait still holds.
  const navigate::RouteTiming none(n.net, n.tg, n.times, 0, 0.5);
  CHECK(none.timeline(route, start).waits[1] == doctest::Approx(7.5));
  navigate::NavigatorOptions o;
  for (const double bad : {-0.1, 1.5, std::numeric_limits<double>::infinity(), std::nan("")}) {
    o.signal_arrival_spread = bad;
    CHECK_THROWS_WITH_AS(navigate::check(o),
                         doctest::Contains("need signal_arrival_spread in [0, 1] (got"),
                         InvalidArgument);
  }
}

}  // namespace route_timing_test
