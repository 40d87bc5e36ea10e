// Needs ../shared. The queue simulator on Grid 4x4 and Ingolstadt21 with their own demand: every
// vehicle arrives, none faster than free flow over the edges it drove (summed here from the net),
// departures and arrivals balance at every step, and two runs are identical.
#include <doctest/doctest.h>

#include <string>
#include <vector>

#include "dynroute/io/sumo_net.hpp"
#include "dynroute/io/sumo_routes.hpp"
#include "dynroute/sim/queue_simulator.hpp"
#include "support/shared_data.hpp"

namespace test_queue_sim_nets {

using namespace dynroute;

namespace {

struct Scenario {
  std::string name, net, routes;
};

// Free-flow seconds of a route, from the net itself: each edge's length / speed limit, and the
// via time of the connection between consecutive edges.
double free_flow_seconds(const road::RoadNetwork& net, const std::vector<road::EdgeId>& route) {
  double seconds = 0;
  for (std::size_t i = 0; i < route.size(); ++i) {
    seconds += net.edge_length(route[i]) / net.edge_speed(route[i], road::passenger);
    if (i == 0) continue;
    double via = INFINITY;
    for (const road::Connection& c : net.connections) {
      if (c.from == route[i - 1] && c.to == route[i]) via = std::min(via, c.via_time);
    }
    seconds += via;
  }
  return seconds;
}

}  // namespace

TEST_CASE("every vehicle arrives, none faster than free flow, and the run is deterministic") {
  const Scenario scenarios[] = {
      {"Grid 4x4", "data/resco/grid4x4/grid4x4.net.xml", "data/resco/grid4x4/grid4x4_1.rou.xml"},
      {"Ingolstadt21", "data/resco/ingolstadt21/ingolstadt21.net.xml",
       "data/resco/ingolstadt21/ingolstadt21.rou.xml"},
  };
  for (const Scenario& s : scenarios) {
    CAPTURE(s.name);
    const road::RoadNetwork net = io::read_sumo_net(testing::shared_path(s.net).string());
    const road::TurnGraph tg = road::build_turn_graph(net);
    const auto demand = io::read_sumo_routes(testing::shared_path(s.routes).string(), net);
    sim::QueueSimulator sim(net, tg, demand), again(net, tg, demand);
    std::size_t departed = 0, arrived = 0;
    while (!sim.finished() && sim.time() < 20 * 3600) {
      sim.step();
      again.step();
      departed += sim.departed().size();
      arrived += sim.arrived().size();
      REQUIRE(departed - arrived == sim.running());
    }
    REQUIRE(sim.finished());
    CHECK(arrived + sim.rejected().size() == demand.size());
    std::size_t record = 0, no_faster = 0, identical = 0;
    for (const io::Demand& d : demand) {
      if (record < sim.trips().size() && sim.trips()[record].id == d.id) {
        const sim::TripRecord& t = sim.trips()[record];
        CHECK(t.arrived >= t.inserted);
        if (!d.is_trip()) {
          no_faster += t.arrived - t.inserted >= free_flow_seconds(net, d.route) - 1e-6 ? 1 : 0;
        } else {
          ++no_faster;  // routed by the simulator: checked through free_flow_time below
          CHECK(t.arrived - t.inserted >= t.free_flow_time - 1e-6);
        }
        const sim::TripRecord& u = again.trips()[record];
        identical +=
            (u.arrived == t.arrived && u.inserted == t.inserted && u.route_length == t.route_length)
                ? 1
                : 0;
        ++record;
      }
    }
    CHECK(record == sim.trips().size());
    CHECK(no_faster == record);
    CHECK(identical == record);
    MESSAGE(s.name << ": " << arrived << " arrived, " << sim.rejected().size()
                   << " not drivable by cars, last arrival at " << sim.time() << " s");
  }
}

}  // namespace test_queue_sim_nets
