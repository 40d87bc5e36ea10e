// The SUMO adapter (examples/sumo/sumo_simulator.hpp) over a scripted stand-in for libsumo: what it
// reads of SUMO each step and what it makes of it, without SUMO. A net written here: E0 has a
// sidewalk (lane 0), a straight-on lane (1, into E1) and a left-turn lane (2, into E2); E1 and E2
// have one lane each and end at dead ends.
#include <doctest/doctest.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

#include "dynroute/io/sumo_net.hpp"
#include "sumo/sumo_simulator.hpp"
#include "sumo/tripinfo.hpp"
#include "support/small_nets.hpp"

namespace test_sumo_adapter {

using namespace dynroute;

namespace {

// What the scripted SUMO shows: per edge and lane, set by the test before each step.
struct Scripted {
  double time = 0;
  std::map<std::string, int> edge_vehicles, lane_halting;
  std::map<std::string, double> edge_speed;
  // Vehicles by id and the road SUMO names for each, beside (if auto_vehicles) one vehicle
  // "on:EDGE" for every edge edge_vehicles gives vehicles.
  std::map<std::string, std::string> vehicle_roads;
  bool auto_vehicles = true;
  int id_lists = 0, road_reads = 0;
  std::map<std::string, int> edge_reads_by_id;
  std::vector<std::string> departed, arrived;
  int edge_reads = 0, lane_reads = 0;
  // One vehicle: its route (SUMO's id and edges), where it is, and the routes set on it.
  std::string route_id = "r0";
  std::vector<std::string> route;
  int route_index = 0;
  std::vector<std::vector<std::string>> routes_set;
};
Scripted scripted;

struct FakeApi {
  struct Error : std::runtime_error {
    using std::runtime_error::runtime_error;
  };
  struct Simulation {
    static void start(const std::vector<std::string>&) {}
    static void close() {}
    static void step() { scripted.time += 1; }
    static double getTime() { return scripted.time; }
    static double getDeltaT() { return 1; }
    static std::vector<std::string> getDepartedIDList() { return scripted.departed; }
    static std::vector<std::string> getArrivedIDList() { return scripted.arrived; }
    static std::vector<std::string> getStartingTeleportIDList() { return {}; }
  };
  struct Vehicle {
    static std::vector<std::string> getIDList() {
      ++scripted.id_lists;
      std::vector<std::string> ids;
      for (const auto& [edge, count] : scripted.edge_vehicles) {
        if (count > 0 && scripted.auto_vehicles) ids.push_back("on:" + edge);
      }
      for (const auto& [id, road] : scripted.vehicle_roads) ids.push_back(id);
      return ids;
    }
    static int getRouteIndex(const std::string&) { return scripted.route_index; }
    static std::string getRoadID(const std::string& v) {
      ++scripted.road_reads;
      if (scripted.vehicle_roads.contains(v)) return scripted.vehicle_roads[v];
      if (v.starts_with("on:")) return v.substr(3);
      return scripted.route[static_cast<std::size_t>(scripted.route_index)];
    }
    static std::string getRouteID(const std::string&) { return scripted.route_id; }
    static std::vector<std::string> getRoute(const std::string&) { return scripted.route; }
    static std::string getLaneID(const std::string& v) { return getRoadID(v) + "_0"; }
    static double getLanePosition(const std::string&) { return 10.0; }
    static void setRoute(const std::string&, const std::vector<std::string>& edges) {
      scripted.routes_set.push_back(edges);
      scripted.route = edges;
      scripted.route_index = 0;
      scripted.route_id += "+";
    }
  };
  struct Edge {
    static int getLastStepVehicleNumber(const std::string& id) {
      ++scripted.edge_reads;
      ++scripted.edge_reads_by_id[id];
      return scripted.edge_vehicles[id];
    }
    static double getLastStepMeanSpeed(const std::string& id) { return scripted.edge_speed[id]; }
  };
  struct Lane {
    static double getLength(const std::string&) { return 100.0; }
    static int getLastStepHaltingNumber(const std::string& id) {
      ++scripted.lane_reads;
      return scripted.lane_halting[id];
    }
  };
  struct TrafficLight {};
};

struct Fork {
  explicit Fork(const std::string& xml = testing::fork_net)
      : net(io::parse_sumo_net(xml, "fork.net.xml")) {}
  road::RoadNetwork net;
  road::TurnGraph tg = road::build_turn_graph(net);
  NodeId edge(const char* id) const { return tg.node_of(net, id); }
  ArcId turn(const char* from, const char* to) const { return tg.turn(edge(from), edge(to)); }
};

// Ten steps of one 10 s interval: E0 holds 3 cars, 4 of them halting in the straight-on lane in
// half the steps, and the sidewalk shows 6 halting pedestrians throughout.
void run_interval(sumo_driver::SumoSimulator<FakeApi>& sim) {
  for (int step = 0; step < 10; ++step) {
    scripted.edge_vehicles = {{"E0", 3}};
    scripted.edge_speed = {{"E0", 2.0}};
    scripted.lane_halting = {{"E0_0", 6}, {"E0_1", step % 2 == 0 ? 4 : 0}, {"E0_2", 0}};
    sim.step();
  }
}

}  // namespace

TEST_CASE("turn queues from the halting vehicles of turn-specific lanes, sidewalks left out") {
  const Fork f;
  scripted = {};
  sumo_driver::SumoSimulator<FakeApi> sim(f.net, f.tg, 10);
  static_assert(navigate::TurnObservingSimulator<sumo_driver::SumoSimulator<FakeApi>>);
  sim.start({"sumo"});
  CHECK_FALSE(sim.observe_turn(f.turn("E0", "E1")).has_value());  // no interval closed yet
  run_interval(sim);
  // Mean queue: 2 cars on lane 1, none on lane 2; 2 s each (no signal). The car lanes' average
  // is 2 s: the straight-on turn waits 2 s more, the left turn 2 s less. (Counting the
  // sidewalk's 6 pedestrians would make the average 6 s.)
  REQUIRE(sim.observe_turn(f.turn("E0", "E1")).has_value());
  REQUIRE(sim.observe_turn(f.turn("E0", "E2")).has_value());
  CHECK(*sim.observe_turn(f.turn("E0", "E1")) == doctest::Approx(2.0));
  CHECK(*sim.observe_turn(f.turn("E0", "E2")) == doctest::Approx(-2.0));
  // The edge's own observation: 3 vehicles at 2 m/s, 100 m.
  const traffic::EdgeObservation e0 = sim.observe(f.edge("E0"));
  CHECK(e0.mean_speed == doctest::Approx(2.0));
  CHECK(e0.travel_time == doctest::Approx(50.0));
  // Only E0's two car lanes were read, and only while E0 held vehicles.
  CHECK(scripted.lane_reads == 20);
  // A quiet interval: no queue anywhere, so no excess either way.
  for (int step = 0; step < 10; ++step) {
    scripted.edge_vehicles = {};
    sim.step();
  }
  REQUIRE(sim.observe_turn(f.turn("E0", "E1")).has_value());
  CHECK(*sim.observe_turn(f.turn("E0", "E1")) == doctest::Approx(0.0));
  CHECK(scripted.lane_reads == 20);
}

TEST_CASE("turn queues: green shares, a shared lane, a bus lane, steps without vehicles") {
  const Fork f(testing::signal_net);
  const ArcArray<std::uint64_t> lanes = road::turn_lanes(f.net, f.tg);
  CHECK(lanes[f.turn("E0", "E1")] == 0b110);  // the bus lane's connection is not a car turn
  CHECK(lanes[f.turn("E0", "E2")] == 0b100);
  scripted = {};
  sumo_driver::SumoSimulator<FakeApi> sim(f.net, f.tg, 10);
  sim.start({"sumo"});
  // E0 holds vehicles in every other step only: then 3 cars halt in lane 1, 6 in lane 2 and 5
  // buses in the bus lane; E4 holds 2 halting cars throughout.
  for (int step = 0; step < 10; ++step) {
    const bool held = step % 2 == 0;
    scripted.edge_vehicles = {{"E0", held ? 14 : 0}, {"E4", 2}};
    scripted.edge_speed = {{"E0", 0.0}, {"E4", 0.0}};
    scripted.lane_halting = {
        {"E0_0", held ? 5 : 0}, {"E0_1", held ? 3 : 0}, {"E0_2", held ? 6 : 0}, {"E4_0", 2}};
    sim.step();
  }
  // Mean queues over the interval's 10 steps: lane 1 1.5 cars at 2 s / 0.5 green = 6 s; lane 2
  // 3 cars at 2 s / 0.375 (the mean of its turns' 0.5 and 0.25) = 16 s; the car lanes' average
  // 11 s. Into E1 (lanes 1 and 2, averaged) no excess; into E2 (lane 2) 5 s.
  const auto into_e1 = sim.observe_turn(f.turn("E0", "E1"));
  const auto into_e2 = sim.observe_turn(f.turn("E0", "E2"));
  REQUIRE(into_e1.has_value());
  REQUIRE(into_e2.has_value());
  CHECK(*into_e1 == doctest::Approx(0.0));
  CHECK(*into_e2 == doctest::Approx(5.0));
  CHECK_FALSE(sim.observe_turn(f.turn("E4", "E0")).has_value());  // a single turn: not specific
  CHECK(scripted.lane_reads == 10);  // E0's two car lanes in the 5 steps it held vehicles
}

TEST_CASE("without a navigator the adapter reads nothing; running counts departures and arrivals") {
  const Fork f;
  scripted = {};
  sumo_driver::SumoSimulator<FakeApi> sim(f.net, f.tg, 10, false);
  sim.start({"sumo"});
  scripted.departed = {"a", "b"};
  sim.step();
  CHECK(sim.running() == 2);
  scripted.departed = {"c"};
  scripted.arrived = {"a"};
  sim.step();
  CHECK(sim.running() == 2);
  CHECK(sim.arrived_total() == 1);
  scripted.departed = {};
  scripted.arrived = {};
  for (int step = 0; step < 20; ++step) sim.step();
  CHECK(scripted.edge_reads == 0);
  CHECK(scripted.lane_reads == 0);
  CHECK(scripted.id_lists == 0);  // not even the list of vehicles
  CHECK(scripted.road_reads == 0);
  CHECK(sim.observe(f.edge("E0")).mean_speed < 0);  // unknown
  CHECK_FALSE(sim.observe_turn(f.turn("E0", "E1")).has_value());
  // Observing, the count is the same; an arrival never seen departing does not wrap it round.
  scripted = {};
  sumo_driver::SumoSimulator<FakeApi> observing(f.net, f.tg, 10);
  observing.start({"sumo"});
  scripted.departed = {"a"};
  observing.step();
  CHECK(observing.running() == 1);
  scripted.departed = {};
  scripted.arrived = {"a", "ghost"};
  observing.step();
  CHECK(observing.running() == 0);
}

TEST_CASE("only the edges SUMO's vehicles are on are read, each once a step") {
  const Fork f;
  scripted = {};
  sumo_driver::SumoSimulator<FakeApi> sim(f.net, f.tg, 10);
  sim.start({"sumo"});
  // Two vehicles name E0 (its count is 3), one is parked on E1 (which counts none), one is in a
  // junction, one teleports (no road), one is on an edge the turn graph does not have. E2 holds
  // nobody.
  scripted.vehicle_roads = {
      {"a", "E0"}, {"p", "E1"}, {"j", ":J1_0_0"}, {"t", ""}, {"x", "walkway"}};
  for (int step = 0; step < 10; ++step) {
    scripted.edge_vehicles = {{"E0", 3}, {"E1", 0}};
    scripted.edge_speed = {{"E0", 2.0}};
    scripted.edge_reads_by_id.clear();
    scripted.id_lists = scripted.road_reads = 0;
    sim.step();
    // E0 and E1 once each; one list of SUMO's vehicles and one road read for each of its six.
    CHECK(scripted.edge_reads_by_id == std::map<std::string, int>{{"E0", 1}, {"E1", 1}});
    CHECK(scripted.id_lists == 1);
    CHECK(scripted.road_reads == 6);
  }
  CHECK(scripted.edge_reads == 20);
  const traffic::EdgeObservation e0 = sim.observe(f.edge("E0"));
  CHECK(e0.vehicles == doctest::Approx(3.0));  // read once a step, not once a vehicle
  CHECK(e0.mean_speed == doctest::Approx(2.0));
  CHECK(sim.observe(f.edge("E1")).vehicles == doctest::Approx(0.0));
  CHECK(sim.observe(f.edge("E1")).mean_speed < 0);  // no vehicle drove it: unknown
  CHECK(sim.observe(f.edge("E2")).mean_speed < 0);
  // A step where SUMO's vehicles are all elsewhere reads no edge, whatever an edge would say:
  // the rule trusts that SUMO's count follows its vehicles' roads (checked against whole runs,
  // docs/design-notes.md), so E2's count of 5 with no vehicle on it is not asked for.
  scripted.vehicle_roads = {{"j", ":J1_0_0"}};
  scripted.auto_vehicles = false;
  scripted.edge_vehicles = {{"E2", 5}};
  sim.step();
  CHECK(scripted.edge_reads == 20);
}

TEST_CASE(
    "the edge listener hears every vehicle's edge each step, from the road reads made anyway") {
  const Fork f;
  scripted = {};
  scripted.auto_vehicles = false;
  sumo_driver::SumoSimulator<FakeApi> sim(f.net, f.tg, 10);
  sim.start({"sumo"});
  std::vector<std::pair<std::string, NodeId>> heard;
  std::vector<double> times;
  sim.on_vehicle_edges([&](const std::string& vehicle, NodeId edge) {
    heard.emplace_back(vehicle, edge);
    times.push_back(sim.time());
  });
  // On an edge, in a junction, teleporting, on an edge outside the turn graph.
  scripted.vehicle_roads = {{"a", "E0"}, {"j", ":J1_0_0"}, {"t", ""}, {"x", "walkway"}};
  scripted.road_reads = 0;
  sim.step();
  CHECK(scripted.road_reads == 4);  // one read each, shared by the observation and the listener
  using Heard = std::vector<std::pair<std::string, NodeId>>;
  CHECK(heard == Heard{{"a", f.edge("E0")},
                       {"j", NodeId::invalid()},
                       {"t", NodeId::invalid()},
                       {"x", NodeId::invalid()}});
  CHECK(times == std::vector<double>(4, 1.0));  // the step's new time
  heard.clear();
  scripted.vehicle_roads = {{"a", "E2"}};
  sim.step();
  CHECK(heard == Heard{{"a", f.edge("E2")}});
  // Without a navigator nothing is read, and nothing heard.
  sumo_driver::SumoSimulator<FakeApi> quiet(f.net, f.tg, 10, false);
  quiet.start({"sumo"});
  bool called = false;
  quiet.on_vehicle_edges([&](const std::string&, NodeId) { called = true; });
  quiet.step();
  CHECK_FALSE(called);
}

TEST_CASE("teleports by cause from SUMO's warnings, summed per group beside TraCI's count") {
  const std::filesystem::path log =
      std::filesystem::temp_directory_path() /
      ("dynroute_test_sumo_warnings." + std::to_string(::getpid()) + ".log");
  std::ofstream(log)
      << "Warning: Teleporting vehicle 'a'; waited too long (jam), lane='e_0', time=10.00.\n"
         "Warning: Vehicle 'a' ends teleporting on edge 'f', time=12.00.\n"
         "Warning: Teleporting vehicle 'a'; waited too long (yield), lane='f_0', time=40.00.\n"
         "Warning: Teleporting vehicle 'b:1'; waited too long (wrong lane), lane='e_1', "
         "time=50.00.\n"
         "Warning: Teleporting vehicle 'c'; junction collision with vehicle 'a', lane=':j_0_0', "
         "gap=-0.5, time=60.00 stage=move.\n"
         "Warning: Teleporting vehicle 'd'; stuck for an unheard-of reason, time=70.00.\n"
         "Warning: Teleporting vehicle 'b:1'; waited too long (jam, highway), lane='e_1', "
         "time=80.00.\n"
         "Warning: Teleporting vehicle 'c' after earlier collision, lane='e_0', time=90.00.\n"
         "Warning: Teleporting vehicle 'd'; waited too long (blocked), lane='collision_0', "
         "time=95.00.\n"
         "Warning: Vehicle 'e' performs emergency braking on lane 'e_0', decel=9.0.\n"
         "Warning: Teleporting vehicle 'cut off\n";
  const auto causes = sumo_driver::read_teleport_log(log.string());
  std::filesystem::remove(log);
  REQUIRE(causes.size() == 4);  // neither the emergency brake nor the cut-off line counts
  using Counts = sumo_driver::TeleportCounts;
  CHECK(causes.at("a") == Counts{1, 1, 0, 0, 0});
  CHECK(causes.at("b:1") == Counts{1, 0, 1, 0, 0});
  CHECK(causes.at("c") == Counts{0, 0, 0, 2, 0});
  CHECK(causes.at("d") == Counts{0, 0, 0, 0, 2});  // (a lane's name is no reason)
  CHECK(sumo_driver::read_teleport_log("/nonexistent/dir/sumo-warnings.log").empty());

  std::unordered_map<std::string, sumo_driver::Trip> trips;
  trips["a"].arrived = true;
  trips["b:1"].arrived = false;
  const std::unordered_map<std::string, int> started = {{"a", 2}, {"b:1", 2}, {"c", 1}};
  const std::vector<std::string> group = {"a", "b:1"};
  const auto g = sumo_driver::summarise(trips, group, started, causes);
  CHECK(g.teleports == 4);
  REQUIRE(g.teleports_by_cause.has_value());
  const std::map<std::string, long> expected = {
      {"jam", 2}, {"yield", 1}, {"wrong_lane", 1}, {"collision", 0}, {"other", 0}};
  CHECK(*g.teleports_by_cause == expected);
}

TEST_CASE("a route the vehicle drives already is not set again; another one is") {
  const Fork f;
  scripted = {};
  scripted.route = {"E0", "E1"};
  sumo_driver::SumoSimulator<FakeApi> sim(f.net, f.tg, 10);
  sim.start({"sumo"});
  const auto at = sim.position("v");
  REQUIRE(at.has_value());
  CHECK(at->edge == f.edge("E0"));
  const std::vector<NodeId> same = {f.edge("E0"), f.edge("E1")};
  const std::vector<NodeId> other = {f.edge("E0"), f.edge("E2")};
  CHECK(sim.set_route("v", same));  // taken as set: SUMO has it
  CHECK(scripted.routes_set.empty());
  CHECK(sim.set_route("v", other));
  REQUIRE(scripted.routes_set.size() == 1);
  CHECK(scripted.routes_set[0] == std::vector<std::string>{"E0", "E2"});
  // Read again after a route was set: the new one is what the vehicle drives.
  const auto again = sim.position("v");
  REQUIRE(again.has_value());
  CHECK(again->route == other);
  CHECK(sim.set_route("v", other));
  CHECK(scripted.routes_set.size() == 1);
  CHECK(sim.set_route("v", same));  // back to E1: set
  CHECK(scripted.routes_set.size() == 2);
}

TEST_CASE("a lane's index from SUMO's lane id") {
  CHECK(sumo_driver::lane_index("E0_0") == 0u);
  CHECK(sumo_driver::lane_index("-24634510#18_2") == 2u);
  CHECK(sumo_driver::lane_index("a_b_12") == 12u);
  CHECK_FALSE(sumo_driver::lane_index("E0").has_value());
  CHECK_FALSE(sumo_driver::lane_index("E0_").has_value());
  CHECK_FALSE(sumo_driver::lane_index("E0_x").has_value());
  CHECK_FALSE(sumo_driver::lane_index("E0_99999999999").has_value());
}

}  // namespace test_sumo_adapter
