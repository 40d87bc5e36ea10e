// navigate::CandidateBuilder on the diamond (tests/support/small_nets.hpp): from "in" to "out" the
// alternatives are north (n1, n2: 400 m) and south (s1, s2: 410 m).
#include <doctest/doctest.h>

#include <cmath>
#include <initializer_list>
#include <limits>
#include <optional>
#include <random>
#include <set>
#include <span>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "dynroute/io/sumo_net.hpp"
#include "dynroute/navigate/candidate_builder.hpp"
#include "support/small_nets.hpp"

namespace candidate_builder_test {

using namespace dynroute;

// The diamond, or another small net with the same edge names (in, n1, n2, s1, s2, out).
struct Diamond {
  explicit Diamond(const std::string& text = testing::diamond_net)
      : net(io::parse_sumo_net(text, "small.net.xml")) {}

  road::RoadNetwork net;
  road::TurnGraph tg = road::build_turn_graph(net);
  navigate::NavigatorOptions options;
  navigate::TrafficState traffic{net, tg, options.interval, 0};
  navigate::RouteTiming timing{net, tg, traffic.current(), options.signal_lookahead};
  navigate::Coordinator coordinator{net, tg, options.coordination};
  navigate::VehicleTracker tracker{net, tg, options, traffic.free_flow(), coordinator};
  navigate::CandidateBuilder builder{net, tg, traffic, timing, options};
  NodeArray<double> no_delay = NodeArray<double>(tg.graph.num_nodes(), 0.0);
  navigate::CandidateBuilder::Query query{tg.graph};
  std::vector<NodeId> north = route({"in", "n1", "n2", "out"});
  std::vector<NodeId> south = route({"in", "s1", "s2", "out"});

  NodeId operator[](const char* edge) const { return tg.node_of(net, edge); }
  std::vector<NodeId> route(std::initializer_list<const char*> edges) const {
    std::vector<NodeId> out;
    for (const char* e : edges) out.push_back((*this)[e]);
    return out;
  }
  // A vehicle 50 m before the end of "in" on `plan`, due at 12 s.
  navigate::DueDecision due(const std::string& name, navigate::TrackedVehicle& v,
                            std::vector<NodeId> plan) const {
    v.plan = plan;
    navigate::VehiclePosition at;
    at.edge = (*this)["in"];
    at.distance_left = 50;
    at.route = std::move(plan);
    navigate::DueDecision d(name, v, at, (*this)["out"]);
    d.now = 12;
    d.seed = 7;
    return d;
  }
};

TEST_CASE("candidate builder: the alternatives, their context and one timeline each") {
  Diamond g;
  const std::string name = "v";
  navigate::TrackedVehicle& v = g.tracker.control(name, {.mandatory = {g["s2"]}, .avoid = {}});
  navigate::DueDecision d = g.due(name, v, g.north);
  g.builder.build(d, g.query, g.no_delay);
  CHECK_FALSE(d.error);
  REQUIRE(d.paths == 2);
  REQUIRE(d.context.candidates.size() == 2);
  CHECK(d.context.candidates[0].nodes == g.north);
  CHECK(d.context.candidates[1].nodes == g.south);
  CHECK(d.context.vehicle == "v");
  CHECK(d.context.current_edge == "in");
  CHECK(d.context.target_edge == "out");
  CHECK(d.context.next_junction.id == "J1");
  CHECK_FALSE(d.context.next_junction.traffic_light);
  CHECK(d.context.preferences.mandatory == std::vector<std::string>{"s2"});
  CHECK(d.context.candidates[1].mandatory_covered == std::vector<std::string>{"s2"});
  // Each candidate's entry times are its timeline from the moment it leaves "in".
  REQUIRE(d.entry_times.size() == 2);
  const double leaves = d.now + g.timing.seconds_to_edge_end(d.at);
  for (std::size_t i = 0; i < 2; ++i) {
    CHECK(d.entry_times[i] == g.timing.timeline(d.context.candidates[i].nodes, leaves).entries);
    CHECK(d.context.candidates[i].time_samples.size() == g.options.samples);
  }
  CHECK(d.plan_time == doctest::Approx(g.timing.route_time(g.north)));
  CHECK(d.context.candidates[0].expected_time < d.context.candidates[1].expected_time);
}

TEST_CASE(
    "candidate builder: once the detours are spent, only candidates no slower than the plan") {
  Diamond g;
  const std::string name = "v";
  navigate::TrackedVehicle& v = g.tracker.control(name, {});
  v.detours = g.options.max_detours;
  navigate::DueDecision d = g.due(name, v, g.north);
  g.builder.build(d, g.query, g.no_delay);
  CHECK(d.paths == 2);  // counted before the cut
  REQUIRE(d.context.candidates.size() == 1);
  CHECK(d.context.candidates[0].nodes == g.north);
  CHECK(d.entry_times.size() == 1);
  // On the slower plan the plan's way stays, and so does the faster one.
  navigate::TrackedVehicle& w = g.tracker.control("w", {});
  w.detours = g.options.max_detours;
  const std::string w_name = "w";
  navigate::DueDecision e = g.due(w_name, w, g.south);
  g.builder.build(e, g.query, g.no_delay);
  CHECK(e.context.candidates.size() == 2);
}

TEST_CASE("candidate builder: a cut-off target gives no paths; a load delay steers the search") {
  Diamond g;
  const std::string name = "v";
  navigate::TrackedVehicle& v =
      g.tracker.control(name, {.mandatory = {}, .avoid = {g["n1"], g["s1"]}});
  navigate::DueDecision d = g.due(name, v, g.north);
  g.builder.build(d, g.query, g.no_delay);
  CHECK(d.paths == 0);
  CHECK(d.context.candidates.empty());
  // Off its plan (it drives south, the plan went north): no plan time.
  navigate::TrackedVehicle& w = g.tracker.control("w", {});
  const std::string w_name = "w";
  navigate::DueDecision e = g.due(w_name, w, g.route({"in", "spur", "end"}));
  g.builder.build(e, g.query, g.no_delay);
  CHECK(std::isinf(e.plan_time));
  // A large delay on n1 makes south the first alternative.
  NodeArray<double> delay = g.no_delay;
  delay[g["n1"]] = 1000;
  navigate::TrackedVehicle& x = g.tracker.control("x", {});
  const std::string x_name = "x";
  navigate::DueDecision f = g.due(x_name, x, g.north);
  g.builder.build(f, g.query, delay);
  REQUIRE_FALSE(f.context.candidates.empty());
  CHECK(f.context.candidates[0].nodes == g.south);
}

TEST_CASE("a route passes a junction twice, or turns around: against oracles, on random routes") {
  Diamond g(testing::u_turn_net);
  CHECK(road::passes_a_junction_twice(g.net, g.tg, g.route({"in", "side", "back", "s1"})));
  CHECK(road::has_u_turn(g.net, g.tg, g.route({"in", "side", "back", "s1"})));
  CHECK_FALSE(road::has_u_turn(g.net, g.tg, g.route({"in", "side"})));
  {  // A signalised turnaround does not yield to the other streams: the signal orders them.
    Diamond h(testing::u_turn_net);
    const std::vector<NodeId> round = h.route({"side", "back"});
    road::Connection& link = h.net.connections[h.tg.connection[h.tg.turn(round[0], round[1])]];
    link.state = 's';
    CHECK(road::has_u_turn(h.net, h.tg, round, true));
    link.traffic_light = road::TrafficLightId(0);
    link.state = 'g';
    CHECK_FALSE(road::has_u_turn(h.net, h.tg, round, true));
    CHECK(road::has_u_turn(h.net, h.tg, round));
  }
  CHECK_FALSE(road::passes_a_junction_twice(g.net, g.tg, g.route({"in", "side"})));
  CHECK_FALSE(road::passes_a_junction_twice(g.net, g.tg, g.north));
  CHECK_FALSE(road::passes_a_junction_twice(g.net, g.tg, {}));
  // Oracle: the route's junctions (start of the first edge, end of each) put in a set.
  std::mt19937_64 rng(23);
  const std::size_t edges = g.tg.graph.num_nodes();
  std::size_t twice = 0, u_turns = 0;
  for (int trial = 0; trial < 500; ++trial) {
    std::vector<NodeId> nodes(1 + rng() % 5);
    for (NodeId& v : nodes) v = NodeId(static_cast<std::uint32_t>(rng() % edges));
    std::set<std::string> met{g.net.junctions[g.net.edges[g.tg.edge[nodes[0]]].from].id};
    bool repeated = false;
    for (NodeId v : nodes) {
      repeated |= !met.insert(g.net.junctions[g.net.edges[g.tg.edge[v]].to].id).second;
    }
    CHECK(road::passes_a_junction_twice(g.net, g.tg, nodes) == repeated);
    twice += repeated;
    // Oracle: a connection of the net between two consecutive edges with dir="t".
    bool turnaround = false;
    for (std::size_t i = 1; i < nodes.size(); ++i) {
      for (const road::Connection& c : g.net.connections) {
        turnaround |=
            c.from == g.tg.edge[nodes[i - 1]] && c.to == g.tg.edge[nodes[i]] && c.direction == 't';
      }
    }
    CHECK(road::has_u_turn(g.net, g.tg, nodes) == turnaround);
    CHECK(road::has_u_turn(g.net, g.tg, nodes, true) == turnaround);  // (the net's one yields)
    u_turns += turnaround;
  }
  CHECK(twice > 50);  // both answers were exercised
  CHECK(twice < 450);
  CHECK(u_turns > 5);
}

TEST_CASE("candidate builder: a way through a U-turn is left out while a way without one exists") {
  Diamond g(testing::u_turn_net);  // (by the default rule: the U-turn yields)
  const std::string name = "v", w_name = "w";
  navigate::TrackedVehicle& v = g.tracker.control(name, {});
  navigate::DueDecision d = g.due(name, v, g.north);
  g.builder.build(d, g.query, g.no_delay);
  CHECK(d.left_out.looping == 1);  // south through side and back passed J1 twice
  REQUIRE(d.context.candidates.size() == 1);
  CHECK(d.context.candidates[0].nodes == g.north);
  CHECK(d.paths == 1);  // nothing left to decide
  // To s2 the U-turn is the only way: it stays.
  navigate::TrackedVehicle& w = g.tracker.control(w_name, {});
  navigate::DueDecision e = g.due(w_name, w, g.route({"in", "side", "back", "s1", "s2"}));
  e.target = g["s2"];
  g.builder.build(e, g.query, g.no_delay);
  CHECK(e.left_out.looping == 0);
  REQUIRE(e.context.candidates.size() == 1);
  CHECK(e.context.candidates[0].nodes == g.route({"in", "side", "back", "s1", "s2"}));
}

TEST_CASE("candidate builder: the plan's own way stays although it turns round") {
  Diamond g(testing::u_turn_net);
  const std::string name = "v";
  navigate::TrackedVehicle& v = g.tracker.control(name, {});
  const std::vector<NodeId> round = g.route({"in", "side", "back", "s1", "s2", "out"});
  for (const std::size_t detours : {std::size_t{0}, g.options.max_detours}) {
    CAPTURE(detours);
    v.detours = detours;
    navigate::DueDecision d = g.due(name, v, round);
    g.builder.build(d, g.query, g.no_delay);
    CHECK(d.left_out.looping == 0);
    const auto& c = d.context.candidates;
    CHECK(std::any_of(c.begin(), c.end(), [&](const auto& x) { return x.nodes == round; }));
  }
}

TEST_CASE("candidate builder: the loop rule's four settings") {
  using navigate::Loops;
  // The link from side to back: a turnaround (t) or a right turn (r) that yields (m, s) or not (M).
  for (const auto& [rule, link, offered] :
       {std::tuple{Loops::allowed, "t\" state=\"m", 2},
        std::tuple{Loops::no_yielding_u_turns, "t\" state=\"m", 1},
        std::tuple{Loops::no_yielding_u_turns, "t\" state=\"s", 1},
        std::tuple{Loops::no_yielding_u_turns, "t\" state=\"M", 2},
        std::tuple{Loops::no_u_turns, "t\" state=\"M", 1},
        std::tuple{Loops::no_u_turns, "r\" state=\"m", 2},
        std::tuple{Loops::no_revisits, "r\" state=\"m", 1},
        std::tuple{Loops::no_revisits, "t\" state=\"M", 1}}) {
    CAPTURE(navigate::loops_name(rule));
    CAPTURE(link);
    std::string text = testing::u_turn_net;
    const std::string yields = R"(dir="t" state="m")";
    text.replace(text.find(yields), yields.size(), std::string(R"(dir=")") + link + '"');
    Diamond g(text);
    g.options.loops = rule;
    const std::string name = "v";
    navigate::TrackedVehicle& v = g.tracker.control(name, {});
    navigate::DueDecision d = g.due(name, v, g.north);
    g.builder.build(d, g.query, g.no_delay);
    CHECK(d.context.candidates.size() == static_cast<std::size_t>(offered));
    CHECK(d.left_out.looping == static_cast<std::size_t>(2 - offered));
    CHECK(d.context.candidates[0].nodes == g.north);
  }
  navigate::CandidatesLeftOut sum{1, 2, 5};
  sum += {3, 4, 6};
  CHECK(sum.saturated == 4);
  CHECK(sum.looping == 6);
  CHECK(sum.turning == 11);
  for (const char* name : navigate::loops_names) {
    CHECK(std::string(navigate::loops_name(navigate::loops_from_name(name))) == name);
  }
  CHECK_THROWS_WITH_AS(navigate::loops_from_name("sometimes"),
                       doctest::Contains("unknown loop rule 'sometimes'"), InvalidArgument);
}

TEST_CASE("candidate builder: a batch on two threads builds what one call builds") {
  Diamond g;
  g.options.threads = 2;
  navigate::CandidateBuilder two(g.net, g.tg, g.traffic, g.timing, g.options);
  std::vector<std::string> names = {"a", "b", "c"};
  std::vector<navigate::DueDecision> batch, alone;
  for (const std::string& n : names) {
    navigate::TrackedVehicle& v = g.tracker.control(n, {});
    batch.push_back(g.due(n, v, g.north));
    alone.push_back(g.due(n, v, g.north));
  }
  for (std::size_t i = 0; i < batch.size(); ++i) batch[i].seed = alone[i].seed = 10 + i;
  two.build_batch(batch, g.coordinator, 12);
  for (std::size_t i = 0; i < batch.size(); ++i) {
    g.builder.build(alone[i], g.query, g.no_delay);
    REQUIRE(batch[i].context.candidates.size() == alone[i].context.candidates.size());
    for (std::size_t c = 0; c < batch[i].context.candidates.size(); ++c) {
      CHECK(batch[i].context.candidates[c].time_samples ==
            alone[i].context.candidates[c].time_samples);
    }
  }
  // Different seeds, different draws.
  CHECK(batch[0].context.candidates[0].time_samples != batch[1].context.candidates[0].time_samples);
}

}  // namespace candidate_builder_test

namespace candidate_builder_test {

TEST_CASE("do no harm: the plan's way built alongside, and kept unless the choice gains enough") {
  Diamond g;
  g.options.hold_gain = 2;  // on (the share at 0: the gain alone judges at first)
  const std::string name = "v";
  navigate::TrackedVehicle& v = g.tracker.control(name, {});
  navigate::DueDecision d = g.due(name, v, g.south);  // on the slower way: north gains 10 m
  g.builder.build(d, g.query, g.no_delay);
  REQUIRE(d.context.candidates.size() == 2);  // the plan's way is not offered twice
  CHECK(d.plan_way.nodes == g.south);
  CHECK(d.plan_way.time_samples == d.context.candidates[1].time_samples);  // same seed, same way
  CHECK(d.entry_times.size() == 2);
  const decision::Candidate& north = d.context.candidates[0];
  REQUIRE(north.nodes == g.north);
  const double gain = d.plan_way.expected_time - north.expected_time;
  REQUIRE(gain > 0);
  // Staying on the plan is never held; the faster way is held only below the thresholds.
  CHECK_FALSE(navigate::keeps_plan(d, d.context.candidates[1], g.options));
  g.options.hold_gain = gain - 0.01;
  CHECK_FALSE(navigate::keeps_plan(d, north, g.options));
  g.options.hold_gain = gain + 0.01;
  CHECK(navigate::keeps_plan(d, north, g.options));
  // The share of the paired draws in which north is faster decides at its own value.
  g.options.hold_gain = 0;
  const std::size_t draws = north.time_samples.size();
  REQUIRE(draws == g.options.samples);
  std::size_t faster = 0;
  for (std::size_t s = 0; s < draws; ++s) {
    faster += north.time_samples[s] < d.plan_way.time_samples[s] ? 1 : 0;
  }
  REQUIRE(faster > 0);
  g.options.hold_share = static_cast<double>(faster) / static_cast<double>(draws);
  CHECK_FALSE(navigate::keeps_plan(d, north, g.options));
  decision::Candidate slower_once = north;  // one winning draw turned into a loss
  for (std::size_t s = 0; s < draws; ++s) {
    if (slower_once.time_samples[s] < d.plan_way.time_samples[s]) {
      slower_once.time_samples[s] = d.plan_way.time_samples[s] + 1;
      break;
    }
  }
  CHECK(navigate::keeps_plan(d, slower_once, g.options));
  // Off (both 0): the policy's choice stands; off the plan: nothing to keep.
  const double share = g.options.hold_share;
  g.options.hold_share = 0;
  CHECK_FALSE(navigate::keeps_plan(d, slower_once, g.options));
  g.options.hold_share = share;
  d.plan_way = {};
  CHECK_FALSE(navigate::keeps_plan(d, slower_once, g.options));
  g.options.hold_share = 1.5;
  CHECK_THROWS_WITH_AS(navigate::check(g.options),
                       doctest::Contains("hold_share in [0, 1] (got 1.5"), InvalidArgument);
}

}  // namespace candidate_builder_test

namespace candidate_builder_test {

// Reports 25 vehicles on s1 (storage 210 m / 7.5 m = 28: occupancy 0.89) and none elsewhere.
// A simulator whose one observed edge holds `vehicles` (by default s1, nearly full).
struct Jammed {
  const Diamond* g;
  const char* edge = "s1";
  double vehicles = 25;
  double now = 30;
  double time() const { return now; }
  double step_length() const { return 1; }
  std::vector<std::string> departed() const { return {}; }
  std::vector<std::string> arrived() const { return {}; }
  std::vector<std::string> vanished() const { return {}; }
  std::optional<navigate::VehiclePosition> position(const std::string&) const { return {}; }
  traffic::EdgeObservation observe(NodeId edge) const {
    return {.mean_speed = 13.9,
            .vehicles = edge == (*g)[this->edge] ? vehicles : 0.0,
            .travel_time = -1,
            .entered = 0};
  }
  std::optional<double> signal_wait(ArcId) const { return {}; }
  bool set_route(const std::string&, std::span<const NodeId>) { return false; }
};

TEST_CASE("storage: capacity from lanes and length, occupancy from the latest observation") {
  Diamond g;
  const traffic::StorageModel& storage = g.traffic.storage();
  CHECK(storage.capacity(g["in"]) == doctest::Approx(2 * 300 / 7.5));
  CHECK(storage.capacity(g["s1"]) == doctest::Approx(210 / 7.5));
  CHECK(storage.occupancy(g["s1"]) == 0);
  REQUIRE(g.traffic.update(Jammed{&g}, [](NodeId, const traffic::EdgeObservation&) {}));
  CHECK(g.traffic.storage().occupancy(g["s1"]) == doctest::Approx(25 / 28.0));
  CHECK(g.traffic.storage().occupancy(g["n1"]) == 0);
  CHECK_THROWS_WITH_AS(traffic::StorageModel(g.net, g.tg, {.jam_spacing = 0}),
                       doctest::Contains("need a finite jam_spacing > 0"), InvalidArgument);
}

TEST_CASE("spillback: no way into a saturated edge off the plan; the plan's own way stays") {
  Diamond g;
  g.traffic.update(Jammed{&g}, [](NodeId, const traffic::EdgeObservation&) {});
  g.options.saturation = 0.8;
  const std::string name = "v", w_name = "w";
  navigate::TrackedVehicle& v = g.tracker.control(name, {});
  navigate::DueDecision d = g.due(name, v, g.north);  // south would send it into s1
  d.now = 40;
  g.builder.build(d, g.query, g.no_delay);
  CHECK(d.paths == 2);  // counted before the cut: there was a choice
  REQUIRE(d.context.candidates.size() == 1);
  CHECK(d.context.candidates[0].nodes == g.north);
  CHECK(d.entry_times.size() == 1);
  CHECK(d.left_out.saturated == 1);
  navigate::TrackedVehicle& w = g.tracker.control(w_name, {});
  navigate::DueDecision e = g.due(w_name, w, g.south);  // already bound through s1: it may stay
  e.now = 40;
  g.builder.build(e, g.query, g.no_delay);
  CHECK(e.context.candidates.size() == 2);
  CHECK(e.left_out.saturated == 0);
  g.options.saturation = 0.9;  // below the threshold: both offered
  navigate::DueDecision f = g.due(name, v, g.north);
  f.now = 40;
  g.builder.build(f, g.query, g.no_delay);
  CHECK(f.context.candidates.size() == 2);
}

TEST_CASE("queued: a vehicle on a filled edge changes no lanes for another turn") {
  Diamond g;  // "in" stores 2 lanes x 300 m / 7.5 m = 80 vehicles; n1 and s1 leave it apart
  REQUIRE(g.options.keep_turn_occupancy == 0.5);  // (the default)
  std::vector<std::string> names;  // (the tracker keeps a reference to each vehicle's name)
  names.reserve(16);
  const auto offered = [&](double vehicles_on_in, const std::vector<NodeId>& plan,
                           std::vector<NodeId> avoid = {},
                           std::optional<std::uint32_t> lane = std::nullopt) {
    const double now = 30.0 * static_cast<double>(names.size() + 1);
    REQUIRE(g.traffic.update(Jammed{&g, "in", vehicles_on_in, now},
                             [](NodeId, const traffic::EdgeObservation&) {}));
    REQUIRE(g.traffic.storage().occupancy(g["in"]) == doctest::Approx(vehicles_on_in / 80));
    names.push_back("v" + std::to_string(names.size()));
    navigate::TrackedVehicle& v =
        g.tracker.control(names.back(), {.mandatory = {}, .avoid = avoid});
    navigate::DueDecision d = g.due(names.back(), v, plan);
    d.at.lane = lane;
    d.now = now + 10;
    g.builder.build(d, g.query, g.no_delay);
    return d;
  };
  // Lane 1 of "in" leads into n1 only, lane 0 into s1 only. In the lane of its plan's turn a
  // vehicle keeps that turn; in the other lane, the turn that lane leads into needs no lane
  // change and is offered beside the plan's.
  for (const auto& [plan, lane] : {std::pair{g.north, 1u}, std::pair{g.south, 0u}}) {
    const navigate::DueDecision d = offered(40, plan, {}, lane);  // 0.5 of its storage
    REQUIRE(d.context.candidates.size() == 1);
    CHECK(d.context.candidates[0].nodes == plan);
    CHECK(d.left_out.turning == 1);
    CHECK(d.left_out.looping == 0);
    CHECK(d.paths == 1);  // nothing left to decide
  }
  const navigate::DueDecision wrong_lane = offered(40, g.north, {}, 0);
  REQUIRE(wrong_lane.context.candidates.size() == 2);
  CHECK(wrong_lane.context.candidates[0].nodes == g.north);
  CHECK(wrong_lane.context.candidates[1].nodes == g.south);
  CHECK(wrong_lane.left_out.turning == 0);
  CHECK(wrong_lane.left_out.looping == 0);
  CHECK(offered(40, g.south, {}, 1).context.candidates.size() == 2);
  // Its lane not known (a simulator without lanes) or past the lane masks: no lane to keep.
  CHECK(offered(80, g.north).context.candidates.size() == 2);
  CHECK(offered(80, g.north, {}, 63).left_out.turning == 1);  // (a lane that leads nowhere)
  CHECK(offered(80, g.north, {}, 64).context.candidates.size() == 2);
  const navigate::DueDecision light = offered(39, g.north, {}, 1);  // below 0.5: both offered
  CHECK(light.context.candidates.size() == 2);
  CHECK(light.left_out.turning == 0);
  g.options.keep_turn_occupancy = 0;  // off
  CHECK(offered(80, g.north, {}, 1).context.candidates.size() == 2);
  g.options.keep_turn_occupancy = 0.5;
  // Off its plan (the plan does not pass "in"), a vehicle has no turn to keep.
  CHECK(offered(80, g.route({"n1", "n2", "out"}), {}, 1).context.candidates.size() == 2);
  // No alternative keeps the turn (n2 avoided): the plan's own way is the one candidate.
  const navigate::DueDecision only = offered(80, g.north, {g["n2"]}, 1);
  CHECK(only.left_out.turning == 1);
  CHECK(only.left_out.looping == 0);
  REQUIRE(only.context.candidates.size() == 1);
  CHECK(only.context.candidates[0].nodes == g.north);
  CHECK(only.paths == 1);
  // The same with the detours spent: the plan's way is not offered twice.
  names.push_back("spent");
  navigate::TrackedVehicle& spent =
      g.tracker.control(names.back(), {.mandatory = {}, .avoid = {g["n2"]}});
  spent.detours = g.options.max_detours;
  navigate::DueDecision twice = g.due(names.back(), spent, g.north);
  twice.at.lane = 1;
  twice.now = only.now;
  g.builder.build(twice, g.query, g.no_delay);
  REQUIRE(twice.context.candidates.size() == 1);
  CHECK(twice.context.candidates[0].nodes == g.north);
  for (const double bad : {-0.1, std::numeric_limits<double>::infinity(), std::nan("")}) {
    g.options.keep_turn_occupancy = bad;
    CHECK_THROWS_WITH_AS(navigate::check(g.options),
                         doctest::Contains("need a finite keep_turn_occupancy >= 0"),
                         InvalidArgument);
  }
}

TEST_CASE("queued: a lane that leads into both turns keeps both") {
  // The diamond with in's lane 1 leading into s1 as well as n1.
  std::string text = testing::diamond_net;
  const std::string into_s1 = R"(<connection from="in" to="s1" fromLane="0")";
  REQUIRE(text.find(into_s1) != std::string::npos);
  text.insert(text.find(into_s1),
              R"(<connection from="in" to="s1" fromLane="1" toLane="0" dir="r" state="M"/>)");
  Diamond g(text);
  REQUIRE(g.traffic.update(Jammed{&g, "in", 80}, [](NodeId, const traffic::EdgeObservation&) {}));
  const std::string name = "v";
  navigate::TrackedVehicle& v = g.tracker.control(name, {});
  navigate::DueDecision d = g.due(name, v, g.north);
  d.at.lane = 1;
  d.now = 40;
  g.builder.build(d, g.query, g.no_delay);
  CHECK(d.context.candidates.size() == 2);
  CHECK(d.left_out.turning == 0);
}

TEST_CASE("queued and looping at once: each alternative counted once, the plan kept") {
  // u_turn_net with two lanes on "in": lane 0 into side (the yielding U-turn), lane 1 into n1.
  std::string text = testing::u_turn_net;
  const auto replace = [&](const std::string& from, const std::string& to) {
    REQUIRE(text.find(from) != std::string::npos);
    text.replace(text.find(from), from.size(), to);
  };
  replace(R"(<lane id="in_0" index="0" speed="13.9" length="300"/>)",
          R"(<lane id="in_0" index="0" speed="13.9" length="300"/>)"
          R"(<lane id="in_1" index="1" speed="13.9" length="300"/>)");
  replace(R"(<connection from="in" to="n1" fromLane="0")",
          R"(<connection from="in" to="n1" fromLane="1")");
  Diamond g(text);
  const std::vector<NodeId> round = g.route({"in", "side", "back", "s1", "s2", "out"});
  std::vector<std::string> names;
  names.reserve(8);
  const auto build = [&](double vehicles_on_in, std::uint32_t lane, std::vector<NodeId> avoid) {
    const double now = 30.0 * static_cast<double>(names.size() + 1);
    REQUIRE(g.traffic.update(Jammed{&g, "in", vehicles_on_in, now},
                             [](NodeId, const traffic::EdgeObservation&) {}));
    names.push_back("v" + std::to_string(names.size()));
    navigate::TrackedVehicle& v =
        g.tracker.control(names.back(), {.mandatory = {}, .avoid = avoid});
    navigate::DueDecision d = g.due(names.back(), v, g.north);
    d.at.lane = lane;
    d.now = now + 10;
    g.builder.build(d, g.query, g.no_delay);
    return d;
  };
  // Lane 1, queued: the U-turn would need a lane change (turning), counted once.
  navigate::DueDecision d = build(80, 1, {});
  CHECK(d.left_out.turning == 1);
  CHECK(d.left_out.looping == 0);
  REQUIRE(d.context.candidates.size() == 1);
  CHECK(d.context.candidates[0].nodes == g.north);
  // Lane 0, queued: the U-turn needs no lane change but loops; north, the plan, stays.
  d = build(80, 0, {});
  CHECK(d.left_out.turning == 0);
  CHECK(d.left_out.looping == 1);
  REQUIRE(d.context.candidates.size() == 1);
  CHECK(d.context.candidates[0].nodes == g.north);
  // Lane 0 with n2 avoided: the U-turn is the one alternative. Queued, the plan's way replaces
  // it; not queued, the loop rule keeps it (no other way passes).
  d = build(80, 0, {g["n2"]});
  CHECK(d.left_out.turning == 0);
  CHECK(d.left_out.looping == 1);
  REQUIRE(d.context.candidates.size() == 1);
  CHECK(d.context.candidates[0].nodes == g.north);
  d = build(0, 0, {g["n2"]});
  CHECK(d.left_out.looping == 0);
  REQUIRE(d.context.candidates.size() == 1);
  CHECK(d.context.candidates[0].nodes == round);
}

TEST_CASE("candidate builder: the earliest way by the signals' plans joins the alternatives") {
  Diamond g(testing::signal_choice_net);
  g.options.k = 2;
  const std::vector<NodeId> middle = g.route({"in", "m1", "m2", "out"});
  const std::string name = "v";
  navigate::TrackedVehicle& v = g.tracker.control(name, {});
  const auto ways = [&](double now) {
    navigate::DueDecision d = g.due(name, v, g.north);
    d.now = now;
    g.builder.build(d, g.query, g.no_delay);
    REQUIRE_FALSE(d.error);
    std::vector<std::vector<NodeId>> out;
    for (const auto& c : d.context.candidates) out.push_back(c.nodes);
    return out;
  };
  // Off, the candidates are the two alternatives, by the average waits north and middle.
  g.options.earliest_way = false;
  CHECK(ways(12) == std::vector{g.north, middle});
  g.options.earliest_way = true;
  // At about 30 s only south's signal is green: the earliest way, added after them.
  CHECK(ways(12) == std::vector{g.north, middle, g.south});
  // At about 70 s north's is green and south's red: the earliest way is north, listed already.
  CHECK(ways(52) == std::vector{g.north, middle});
  // Through an avoided edge it is not offered.
  const std::string avoiding = "w";  // DueDecision keeps a pointer to the name
  navigate::TrackedVehicle& w = g.tracker.control(avoiding, {.mandatory = {}, .avoid = {g["s2"]}});
  navigate::DueDecision d = g.due(avoiding, w, g.north);
  g.builder.build(d, g.query, g.no_delay);
  REQUIRE(d.context.candidates.size() == 2);
  CHECK(d.context.candidates[1].nodes == middle);
}

TEST_CASE("the earliest way's bound from the reverse tree keeps the search exact") {
  // Past a 10 s lookahead the bound is on for most of each search; with load delays on the edges
  // and the arrivals spread, the bounded search must arrive when the unbounded one does.
  Diamond g(testing::signal_choice_net);
  const navigate::RouteTiming timing(g.net, g.tg, g.traffic.current(), 10, 0.15);
  const StaticDigraph& graph = g.tg.graph;
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> load(0.0, 20.0), clock(0.0, 300.0);
  AlternativesQuery<StaticDigraph, double> alternatives(graph);
  TimeDependentDijkstra<StaticDigraph> bounded(graph), plain(graph);
  const AlternativesOptions o{.k = 2};
  int bound_on = 0;
  for (int round = 0; round < 200; ++round) {
    NodeArray<double> delay(graph.num_nodes(), 0.0);
    for (std::size_t v = 0; v < graph.num_nodes(); ++v)
      delay[NodeId(static_cast<std::uint32_t>(v))] = load(rng);
    const navigate::detail::LoadedTimes loaded{&g.traffic.current(), &delay};
    (void)alternatives.run(loaded, g.traffic.current(), g["in"], g["out"], o);
    const double start = clock(rng);
    const navigate::detail::TimedTurns turns{&timing, &delay, &graph, start};
    const navigate::detail::TreeBound bound{alternatives.reverse_tree(), start, timing.lookahead()};
    REQUIRE(bound.tree != nullptr);
    REQUIRE(plain.run(turns, g["in"], g["out"], start));
    REQUIRE(bounded.run(turns, g["in"], g["out"], start, AllowAll{}, AllowAll{}, bound));
    CHECK(bounded.arrival() == doctest::Approx(plain.arrival()).epsilon(1e-12));
    bound_on += bound(g["n2"], start + 11) > 0;
    // The bound never exceeds the time the search's own metric takes from there.
    for (const char* edge : {"n1", "m1", "s1", "n2", "m2", "s2"}) {
      const double at = start + 11;
      REQUIRE(plain.run(turns, g[edge], g["out"], at));
      CHECK(bound(g[edge], at) <= plain.arrival() - at);
    }
  }
  CHECK(bound_on == 200);
}

}  // namespace candidate_builder_test
