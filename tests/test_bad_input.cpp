// The bad-input matrix over the public API: for each kind of bad input one case, asserting the
// exact exception type and that the message names the culprit (the value, and file:line for
// files), or, where the contract defines a result instead (unreachable targets, s == t, every
// candidate forbidden), that result. The readers' finer matrices live in test_graph_io and
// test_sumo_parse, the LLM reply's in test_llm; this file is the one place that covers each
// surface once.
#include <doctest/doctest.h>
#include <zlib.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "dynroute/decision/policy.hpp"
#include "dynroute/io/grid.hpp"
#include "dynroute/io/sumo_edgedata.hpp"
#include "dynroute/io/sumo_net.hpp"
#include "dynroute/io/sumo_routes.hpp"
#include "dynroute/io/text_graph.hpp"
#include "dynroute/ksp/alternatives.hpp"
#include "dynroute/ksp/k_shortest_paths.hpp"
#include "dynroute/ksp/mandatory.hpp"
#include "dynroute/navigate/navigator.hpp"
#include "dynroute/road/turn_graph.hpp"
#include "dynroute/search/dijkstra.hpp"

namespace test_bad_input {

using namespace dynroute;
namespace fs = std::filesystem;

namespace {

// A diamond: E0 then either Ea, Ec or Eb, Ed, then Ez. No internal lanes, no signals.
const std::string diamond_net = R"(<net version="1.9">
  <edge id="E0" from="J0" to="J1"><lane id="E0_0" index="0" speed="10" length="100"/></edge>
  <edge id="Ea" from="J1" to="J2"><lane id="Ea_0" index="0" speed="10" length="100"/></edge>
  <edge id="Eb" from="J1" to="J3"><lane id="Eb_0" index="0" speed="10" length="120"/></edge>
  <edge id="Ec" from="J2" to="J4"><lane id="Ec_0" index="0" speed="10" length="100"/></edge>
  <edge id="Ed" from="J3" to="J4"><lane id="Ed_0" index="0" speed="10" length="110"/></edge>
  <edge id="Ez" from="J4" to="J5"><lane id="Ez_0" index="0" speed="10" length="50"/></edge>
  <edge id="Eisland" from="J6" to="J7"><lane id="Eisland_0" index="0" speed="10" length="50"/></edge>
  <junction id="J0" type="dead_end" x="0" y="0"/>
  <junction id="J1" type="priority" x="100" y="0"/>
  <junction id="J2" type="priority" x="200" y="50"/>
  <junction id="J3" type="priority" x="200" y="-50"/>
  <junction id="J4" type="priority" x="300" y="0"/>
  <junction id="J5" type="dead_end" x="350" y="0"/>
  <junction id="J6" type="dead_end" x="0" y="500"/>
  <junction id="J7" type="dead_end" x="50" y="500"/>
  <connection from="E0" to="Ea" fromLane="0" toLane="0" dir="l" state="M"/>
  <connection from="E0" to="Eb" fromLane="0" toLane="0" dir="r" state="M"/>
  <connection from="Ea" to="Ec" fromLane="0" toLane="0" dir="r" state="M"/>
  <connection from="Eb" to="Ed" fromLane="0" toLane="0" dir="l" state="M"/>
  <connection from="Ec" to="Ez" fromLane="0" toLane="0" dir="s" state="M"/>
  <connection from="Ed" to="Ez" fromLane="0" toLane="0" dir="s" state="M"/>
</net>
)";

// Runs f, which must throw E; returns the message.
template <class E, class F>
std::string message_of(F&& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  FAIL("no exception of the expected type");
  return {};
}

bool says(const std::string& message, const std::string& part) {
  if (message.find(part) != std::string::npos) return true;
  MESSAGE("'" << part << "' is not in: " << message);
  return false;
}

fs::path temp_file(const std::string& name, const std::string& bytes) {
  const fs::path p = fs::temp_directory_path() / ("dynroute_bad_input_" + name);
  std::ofstream(p, std::ios::binary) << bytes;
  return p;
}

std::string gzip_bytes(const std::string& text) {
  uLongf size = compressBound(static_cast<uLong>(text.size())) + 32;
  std::string out(size, '\0');
  z_stream zs{};
  REQUIRE(deflateInit2(&zs, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) == Z_OK);
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(text.data()));
  zs.avail_in = static_cast<uInt>(text.size());
  zs.next_out = reinterpret_cast<Bytef*>(out.data());
  zs.avail_out = static_cast<uInt>(out.size());
  REQUIRE(deflate(&zs, Z_FINISH) == Z_STREAM_END);
  out.resize(zs.total_out);
  deflateEnd(&zs);
  return out;
}

WeightedGraph<double> path_graph(std::vector<double> weights) {
  std::vector<ArcEnds> arcs;
  for (std::uint32_t i = 0; i < weights.size(); ++i) arcs.push_back({NodeId(i), NodeId(i + 1)});
  return make_weighted_graph<double>(weights.size() + 1, arcs, weights);
}

}  // namespace

TEST_CASE("malformed and truncated files: ParseError naming file and line") {
  const std::string dimacs =
      message_of<ParseError>([] { io::parse_dimacs("p sp 3 2\na 1 2 5\na 2\n", "roads.gr"); });
  CHECK(says(dimacs, "roads.gr:3:"));
  const std::string pace =
      message_of<ParseError>([] { io::parse_pace("p tw 3 2\n1 2\n", "t.gr"); });
  CHECK(says(pace, "t.gr:1: the problem line announces 2 edges, but the file has 1"));
  // A net cut in the middle of an element.
  const std::string cut = diamond_net.substr(0, diamond_net.find("<junction id=\"J3\"") + 20);
  const std::string net = message_of<ParseError>([&] { io::parse_sumo_net(cut, "city.net.xml"); });
  CHECK(says(net, "city.net.xml:12: malformed XML"));  // the line of the cut
  // A gzip file cut in half: the file's path and what is wrong with it.
  const std::string gz = gzip_bytes(diamond_net);
  const fs::path half = temp_file("half.net.xml.gz", gz.substr(0, gz.size() / 2));
  const std::string gzip_message =
      message_of<ParseError>([&] { io::read_sumo_net(half.string()); });
  CHECK(says(gzip_message, half.string() + ": truncated gzip data"));
  const fs::path garbage = temp_file("garbage.net.xml.gz", std::string("\x1f\x8bnot gzip", 10));
  CHECK(says(message_of<ParseError>([&] { io::read_sumo_net(garbage.string()); }),
             garbage.string() + ": corrupt gzip data"));
  // The whole file, compressed, still reads.
  const fs::path whole = temp_file("whole.net.xml.gz", gz);
  CHECK(io::read_sumo_net(whole.string()).edges.size() == 7);
  const std::string missing =
      message_of<ParseError>([] { io::read_sumo_net("/nonexistent/dir/x.net.xml"); });
  CHECK(says(missing, "/nonexistent/dir/x.net.xml: cannot open file"));
  const road::RoadNetwork diamond = io::parse_sumo_net(diamond_net, "diamond.net.xml");
  const std::string demand = message_of<ParseError>([&] {
    io::parse_sumo_routes(
        "<routes>\n<vehicle id=\"a\" depart=\"soon\"><route edges=\"E0\"/>"
        "</vehicle>\n</routes>",
        "d.rou.xml", diamond);
  });
  CHECK(says(demand, "d.rou.xml:2:"));
  CHECK(says(demand, "soon"));
  const std::string edgedata = message_of<ParseError>([&] {
    io::parse_sumo_edgedata("<meandata>\n<interval begin=\"60\" end=\"30\" id=\"d\"/>\n</meandata>",
                            "e.xml", diamond);
  });
  CHECK(says(edgedata, "e.xml:2:"));
  CHECK(says(edgedata, "60"));
}

TEST_CASE("unknown ids: UnknownId with the kind and the id; in files, ParseError at its line") {
  const road::RoadNetwork net = io::parse_sumo_net(diamond_net, "diamond.net.xml");
  const road::TurnGraph tg = road::build_turn_graph(net);
  try {
    (void)tg.node_of(net, "Enope");
    FAIL("accepted");
  } catch (const UnknownId& e) {
    CHECK(e.kind() == "edge");
    CHECK(e.id() == "Enope");
  }
  CHECK(says(message_of<UnknownId>([&] { (void)net.junction("J99"); }), "junction id 'J99'"));
  const std::string demand = message_of<ParseError>([&] {
    io::parse_sumo_routes(
        "<routes>\n\n<trip id=\"t\" depart=\"0\" from=\"E0\" to=\"Enope\"/>\n"
        "</routes>",
        "trips.xml", net);
  });
  CHECK(says(demand, "trips.xml:3:"));
  CHECK(says(demand, "Enope"));
}

TEST_CASE("unreachable targets: no path, by the contract's result, in every query type") {
  const road::RoadNetwork net = io::parse_sumo_net(diamond_net, "diamond.net.xml");
  const road::TurnGraph tg = road::build_turn_graph(net);
  const auto w = road::free_flow_times(net, tg);
  const NodeId s = tg.node_of(net, "E0"), island = tg.node_of(net, "Eisland");
  Dijkstra<StaticDigraph, double> search(tg.graph);
  CHECK_FALSE(search.run(w, s, island));
  CHECK(k_shortest_paths(tg.graph, w, s, island, 5).paths.empty());
  CHECK(alternatives(tg.graph, w, s, island, AlternativesOptions{}).paths.empty());
  CHECK(k_shortest_paths_through_nodes(tg.graph, w, s, {island}, tg.node_of(net, "Ez"), 3)
            .paths.empty());
}

TEST_CASE("NaN, negative and infinite weights") {
  const auto nan_graph = path_graph({1.0, std::nan(""), 2.0});
  Dijkstra<StaticDigraph, double> search(nan_graph.graph);
  const std::string nan_message =
      message_of<InvalidArgument>([&] { search.run(nan_graph.weight, NodeId(0), NodeId(3)); });
  CHECK(says(nan_message, "arc 1 has weight NaN"));
  const auto negative = path_graph({1.0, 2.0, -0.5});
  CHECK(says(message_of<InvalidArgument>([&] {
               (void)k_shortest_paths(negative.graph, negative.weight, NodeId(0), NodeId(3), 2);
             }),
             "arc 2 has weight -0.5"));
  // A NaN length (the similarity metric) is refused too: it made every similarity NaN, and with
  // theta 0 exact_filter kept three paths that share arcs (found on review).
  const auto grid = io::make_grid(3, 3);
  ArcArray<double> lengths(grid.graph.num_arcs(), 1.0);
  lengths[ArcId(0)] = std::nan("");
  AlternativesOptions o;
  o.method = AlternativesMethod::exact_filter;
  o.theta = 0;
  CHECK(says(message_of<InvalidArgument>([&] {
               (void)alternatives(grid.graph, grid.weight, lengths, NodeId(0), NodeId(8), o);
             }),
             "alternatives: arc 0 has length NaN; lengths must be finite and >= 0"));
  // +infinity is documented as an unusable arc: the target beyond it is unreachable.
  const auto closed = path_graph({1.0, INFINITY});
  Dijkstra<StaticDigraph, double> closed_search(closed.graph);
  CHECK_FALSE(closed_search.run(closed.weight, NodeId(0), NodeId(2)));
}

TEST_CASE("empty graphs and ids out of range name the id and the graph's size") {
  const auto empty = make_weighted_graph<double>(0, {}, {});
  Dijkstra<StaticDigraph, double> search(empty.graph);
  CHECK(says(message_of<InvalidArgument>([&] { search.run(empty.weight, NodeId(0), NodeId(0)); }),
             "source node 0 is out of range: the graph has 0 nodes"));
  const auto g = path_graph({1.0});
  CHECK(says(message_of<InvalidArgument>(
                 [&] { (void)k_shortest_paths(g.graph, g.weight, NodeId(0), NodeId(7), 1); }),
             "target node 7 is out of range: the graph has 2 nodes"));
  CHECK(says(message_of<ParseError>([] { io::parse_dimacs("p sp 0 0\n", "empty.gr"); }),
             "empty.gr:1: empty graph: the problem line announces 0 nodes"));
}

TEST_CASE("k = 0 is refused, naming k") {
  const auto g = path_graph({1.0, 2.0});
  CHECK(says(message_of<InvalidArgument>(
                 [&] { (void)k_shortest_paths(g.graph, g.weight, NodeId(0), NodeId(2), 0); }),
             "k is 0"));
  AlternativesOptions o;
  o.k = 0;
  CHECK(says(message_of<InvalidArgument>(
                 [&] { (void)alternatives(g.graph, g.weight, NodeId(0), NodeId(2), o); }),
             "alternatives: k is 0"));
  CHECK(says(message_of<InvalidArgument>([&] {
               (void)k_shortest_paths_through_nodes(g.graph, g.weight, NodeId(0), {}, NodeId(2), 0);
             }),
             "k is 0"));
}

TEST_CASE("s == t: the single path [s] of cost 0 everywhere") {
  const auto g = path_graph({1.0, 2.0});
  const auto ksp = k_shortest_paths(g.graph, g.weight, NodeId(1), NodeId(1), 4);
  REQUIRE(ksp.paths.size() == 1);
  CHECK(ksp.paths[0].nodes == std::vector<NodeId>{NodeId(1)});
  CHECK(ksp.costs[0] == 0);
  const auto alt = alternatives(g.graph, g.weight, NodeId(1), NodeId(1), AlternativesOptions{});
  REQUIRE(alt.paths.size() == 1);
  CHECK(alt.paths[0].arcs.empty());
  Dijkstra<StaticDigraph, double> search(g.graph);
  REQUIRE(search.run(g.weight, NodeId(1), NodeId(1)));
  CHECK(search.target_cost() == 0);
}

TEST_CASE("mandatory edges: unreachable ones give no path, out-of-range ones name the id") {
  const road::RoadNetwork net = io::parse_sumo_net(diamond_net, "diamond.net.xml");
  const road::TurnGraph tg = road::build_turn_graph(net);
  const auto w = road::free_flow_times(net, tg);
  const NodeId s = tg.node_of(net, "E0"), t = tg.node_of(net, "Ez");
  // Ea then Eb: each reachable, but not both in that order.
  CHECK(k_shortest_paths_through_nodes(tg.graph, w, s,
                                       {tg.node_of(net, "Ea"), tg.node_of(net, "Eb")}, t, 3)
            .paths.empty());
  CHECK(says(message_of<InvalidArgument>(
                 [&] { (void)k_shortest_paths_through_nodes(tg.graph, w, s, {NodeId(99)}, t, 1); }),
             "99"));
}

TEST_CASE("every candidate forbidden: each policy still decides, and the rationale says so") {
  decision::DecisionContext ctx;
  ctx.vehicle = "v";
  ctx.current_edge = "E0";
  ctx.target_edge = "Ez";
  ctx.preferences.avoid = {"E0"};
  for (double time : {50.0, 40.0}) {
    decision::Candidate c;
    c.edges = {"E0", time < 45 ? "Ea" : "Eb", "Ez"};
    c.nodes.resize(3);
    c.expected_time = time;
    c.static_cost = time;
    c.variance = 4;
    c.forbidden_hit = {"E0"};
    ctx.candidates.push_back(c);
  }
  const auto rules = decision::RuleBasedPolicy{}.decide(ctx);
  const auto bayes = decision::BayesianPolicy{}.decide(ctx);
  const auto argmin = decision::ArgminPolicy{}.decide(ctx);
  for (const auto* d : {&rules, &bayes, &argmin}) {
    CAPTURE(d->rationale.policy);
    CHECK(d->chosen == 1);  // the faster one: forbidden edges no longer tell them apart
    CHECK(says(d->rationale.text, "Error edges: E0."));
  }
  CHECK(says(rules.rationale.text, "every candidate hits a forbidden edge"));
  decision::DecisionContext none = ctx;
  none.candidates.clear();
  CHECK(says(message_of<InvalidArgument>([&] { (void)decision::RuleBasedPolicy{}.decide(none); }),
             "vehicle 'v' at junction '' has no candidate routes"));
}

namespace {

// A simulator whose reports the test writes: one vehicle's position, the clock, observations.
struct ScriptedSimulator {
  double now = 0;
  std::map<std::string, navigate::VehiclePosition> where;
  traffic::EdgeObservation observation;
  std::vector<std::string> departed_now, none;
  std::vector<std::vector<NodeId>> routes_set;

  double time() const { return now; }
  double step_length() const { return 1; }
  const std::vector<std::string>& departed() const { return departed_now; }
  const std::vector<std::string>& arrived() const { return none; }
  const std::vector<std::string>& vanished() const { return none; }
  std::optional<navigate::VehiclePosition> position(const std::string& v) const {
    const auto it = where.find(v);
    if (it == where.end()) return std::nullopt;
    return it->second;
  }
  traffic::EdgeObservation observe(NodeId) const { return observation; }
  std::optional<double> signal_wait(ArcId) const { return std::nullopt; }
  bool set_route(const std::string&, std::span<const NodeId> route) {
    routes_set.emplace_back(route.begin(), route.end());
    return true;
  }
};
static_assert(navigate::TrafficSimulator<ScriptedSimulator>);

struct Diamond {
  road::RoadNetwork net = io::parse_sumo_net(diamond_net, "diamond.net.xml");
  road::TurnGraph tg = road::build_turn_graph(net);
  NodeId node(const char* id) const { return tg.node_of(net, id); }
  // A vehicle on E0 with its route E0 Ea Ec Ez, `left` metres from E0's end.
  navigate::VehiclePosition on_e0(double left) const {
    return {node("E0"), left, {node("E0"), node("Ea"), node("Ec"), node("Ez")}, 0};
  }
};

// Throws std::logic_error on its first call (a bug in a user's policy), then decides by the rules.
struct ThrowsLogicErrorOnce {
  int calls = 0;
  decision::Decision decide(const decision::DecisionContext& ctx) {
    if (calls++ == 0) throw std::logic_error("policy bug: index table empty");
    return decision::RuleBasedPolicy{}.decide(ctx);
  }
};

}  // namespace

TEST_CASE("the simulator's reports: a clock that goes back, unknown edges, bad positions") {
  const Diamond d;
  ScriptedSimulator sim;
  decision::RuleBasedPolicy policy;
  navigate::NavigatorOptions every_position;  // the script moves vehicles faster than any bound
  every_position.max_speed_factor = 0;
  navigate::Navigator nav(d.net, d.tg, sim, policy, every_position);
  sim.where["v"] = d.on_e0(90);
  sim.departed_now = {"v"};
  nav.control("v");
  sim.now = 10;
  nav.update();
  sim.departed_now.clear();
  sim.now = 5;
  CHECK(says(message_of<InvalidArgument>([&] { nav.update(); }),
             "the simulator's time 5.000000 s is before the previous update's 10.000000 s"));
  // Bad positions do not stop the run: each vehicle is read twice, then released, named.
  sim.now = 11;
  sim.where["v"].edge = NodeId(99);
  sim.where["w"] = d.on_e0(50);
  sim.where["w"].route_index = 7;
  sim.where["x"] = d.on_e0(std::nan(""));
  nav.control("w");  // (they are known already: their positions are read now)
  nav.control("x");
  CHECK_NOTHROW(nav.update());
  REQUIRE(nav.errors().size() == 3);
  CHECK(says(nav.errors()[0].message, "vehicle 'w' at route index 7 of a route of 4 edges"));
  CHECK(says(nav.errors()[1].message, "vehicle 'x' with distance_left NaN m"));
  CHECK(says(nav.errors()[2].message, "vehicle 'v' on edge 99 (the turn graph has"));
  for (const auto& e : nav.errors()) CHECK(e.cause == navigate::ReleaseCause::inconsistent);
  CHECK(nav.stats().released[static_cast<std::size_t>(navigate::ReleaseCause::inconsistent)] == 3);
  sim.where.erase("w");
  sim.where.erase("x");
  // An observation the travel-time model cannot take names the edge.
  sim.where["v"] = d.on_e0(50);
  sim.observation.mean_speed = std::nan("");
  sim.now = 400;  // past the next observation interval
  const std::string obs = message_of<InvalidArgument>([&] { nav.update(); });
  CHECK(says(obs, "::observe: edge 0 has mean_speed NaN; observations must be finite"));
}

TEST_CASE("a policy that throws something other than PolicyFailure: it reaches the caller") {
  const Diamond d;
  ScriptedSimulator sim;
  ThrowsLogicErrorOnce policy;
  navigate::NavigatorOptions every_position;  // the script moves vehicles faster than any bound
  every_position.max_speed_factor = 0;
  navigate::Navigator nav(d.net, d.tg, sim, policy, every_position);
  sim.where["v"] = d.on_e0(90);
  sim.departed_now = {"v"};
  nav.control("v");
  nav.update();  // plans the departure
  const std::size_t routes_before = sim.routes_set.size();
  sim.departed_now.clear();
  sim.now = 1;
  sim.where["v"] = d.on_e0(30);  // within the decision distance: a decision is due
  CHECK(message_of<std::logic_error>([&] { nav.update(); }) == "policy bug: index table empty");
  CHECK(sim.routes_set.size() == routes_before);  // the vehicle keeps its route
  CHECK(nav.stats().decisions == 0);
  // The navigator goes on: v's junction counts as decided, and a second vehicle gets its decision.
  sim.now = 2;
  sim.where["w"] = d.on_e0(90);
  sim.departed_now = {"w"};
  nav.control("w");
  nav.update();
  sim.departed_now.clear();
  sim.now = 3;
  sim.where["w"] = d.on_e0(30);
  nav.update();
  CHECK(policy.calls == 2);
  CHECK(nav.stats().decisions == 1);
  CHECK(sim.routes_set.size() == routes_before + 2);  // w's plan, then its decided route
}

}  // namespace test_bad_input
