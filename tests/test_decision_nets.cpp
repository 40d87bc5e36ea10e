// Needs ../shared (Grid 4x4). The paper's three appendix cases on Grid 4x4, on the free-flow times
// and through the real-time path (observed travel times, a trained Markov model); turn travel
// times. The predictor's accuracy on recorded SUMO series is in test_prediction.cpp.
#include <doctest/doctest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

#include <sys/wait.h>
#include <unistd.h>

#include "dynroute/decision/features.hpp"
#include "dynroute/decision/policy.hpp"
#include "dynroute/dynroute.hpp"
#include "dynroute/io/sumo_net.hpp"
#include "support/shared_data.hpp"

namespace test_decision_nets {

using namespace dynroute;
using namespace dynroute::decision;
namespace fs = std::filesystem;

namespace {

const std::string grid_net = "data/resco/grid4x4/grid4x4.net.xml";

struct Grid {
  road::RoadNetwork net = io::read_sumo_net(dynroute::testing::shared_path(grid_net).string());
  road::TurnGraph tg = road::build_turn_graph(net);
  traffic::TravelTimeModel model{net, tg};
};

// The paper's candidates at junction A2 (path 3 with its OCR typos read as A1A0, A0B0, B0B1).
const std::vector<std::vector<std::string>> appendix_paths = {
    {"A3A2", "A2B2", "B2C2"},
    {"A3A2", "A2A1", "A1B1", "B1B2", "B2C2"},
    {"A3A2", "A2A1", "A1A0", "A0B0", "B0B1", "B1B2", "B2C2"},
};

// Twenty minutes of observations on every edge, near free flow (ratio 1 to 1.15, fixed seed):
// the travel-time model and a Markov model trained on them.
struct RealTime {
  traffic::TravelTimeModel model;
  traffic::MarkovEdgeStates markov;
  // `jammed`, if valid, runs at ten times its free-flow time throughout.
  explicit RealTime(const Grid& g, NodeId jammed = NodeId::invalid())
      : model(g.net, g.tg),
        markov(road::edge_free_flow_times(g.net, g.tg), road::edge_classes(g.net, g.tg)) {
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> ratio(1.0, 1.15);
    for (int interval = 0; interval < 40; ++interval) {
      for (std::uint32_t v = 0; v < g.tg.graph.num_nodes(); ++v) {
        const double slow = NodeId(v) == jammed ? 10.0 : 1.0;
        const double seconds = model.free_flow_edge_time(NodeId(v)) * ratio(rng) * slow;
        model.observe(NodeId(v), {-1, 2, seconds, 1});
        markov.observe(NodeId(v), {-1, 2, seconds, 1});
      }
    }
  }
};

DecisionContext appendix_context(const Grid& g, const Preferences& prefs,
                                 const RealTime* live = nullptr) {
  DecisionContext ctx;
  ctx.vehicle = "veh_42";
  ctx.current_edge = "A3A2";
  const road::Junction& a2 = g.net.junctions[g.net.junction("A2")];
  ctx.next_junction = {a2.id, a2.type, road::is_signalised(a2)};
  ctx.target_edge = "B2C2";
  ctx.preferences = prefs;
  for (const auto& edges : appendix_paths) {
    std::vector<NodeId> nodes;
    for (const auto& e : edges) nodes.push_back(g.tg.node_of(g.net, e));
    ctx.candidates.push_back(
        live ? make_candidate(g.net, g.tg, live->model, &live->markov, nodes, prefs)
             : make_candidate(g.net, g.tg, g.model, nullptr, nodes, prefs));
  }
  return ctx;
}

std::string ranking_text(const Rationale& r, const std::string& criterion) {
  for (const auto& k : r.rankings) {
    if (k.criterion != criterion) continue;
    std::string s;
    for (std::size_t i : k.order) s += std::to_string(i + 1);
    return s;
  }
  return "";
}

}  // namespace

TEST_CASE("appendix case 1: standard route selection picks path 1") {
  const Grid g;
  const DecisionContext ctx = appendix_context(g, {});
  CHECK(ctx.next_junction.type == "traffic_light_right_on_red");
  for (const Decision& d :
       {ArgminPolicy{}.decide(ctx), RuleBasedPolicy{}.decide(ctx), BayesianPolicy{}.decide(ctx)}) {
    CAPTURE(d.rationale.policy);
    CHECK(d.chosen == 0);
    CHECK(ranking_text(d.rationale, "expected time") == "123");  // path1 < path2 < path3
    CHECK(ranking_text(d.rationale, "traffic lights") == "123");
    CHECK(d.rationale.violations.empty());  // error edges: none
    CHECK(d.rationale.text.find("Error edges: none") != std::string::npos);
    if (d.rationale.policy == "bayes") {
      REQUIRE(d.rationale.scores.size() == 3);
      double sum = 0;
      for (const auto& sc : d.rationale.scores) sum += sc.posterior;
      CHECK(sum == doctest::Approx(1.0));
      CHECK(d.rationale.scores[0].log_likelihood > d.rationale.scores[1].log_likelihood);
      CHECK(d.rationale.scores[1].log_likelihood >= d.rationale.scores[2].log_likelihood);
    }
    MESSAGE(d.rationale.policy << ": " << d.rationale.text);
  }
  // The features against the net itself: lengths of the later edges and of the internal lanes
  // between them, and the signalised connections, found by scanning the net's connections.
  for (std::size_t i = 0; i < appendix_paths.size(); ++i) {
    const auto& edges = appendix_paths[i];
    double length = 0;
    int lights = 0;
    for (std::size_t e = 0; e + 1 < edges.size(); ++e) {
      const road::EdgeId from = g.net.edge(edges[e]), to = g.net.edge(edges[e + 1]);
      length += g.net.edge_length(to);
      double via = INFINITY;
      bool signalised = false;
      for (const road::Connection& c : g.net.connections) {
        if (c.from != from || c.to != to) continue;
        via = std::min(via, c.via_length);
        signalised = signalised || c.traffic_light.valid();
      }
      REQUIRE(std::isfinite(via));
      length += via;
      lights += signalised ? 1 : 0;
    }
    CAPTURE(i);
    CHECK(ctx.candidates[i].length == doctest::Approx(length));
    CHECK(ctx.candidates[i].traffic_lights == lights);
    CHECK(ctx.candidates[i].edges == edges);
  }
}

TEST_CASE("a jam on path 1's A2B2, seen in real time, turns the standard case to path 2") {
  const Grid g;
  const RealTime live(g, g.tg.node_of(g.net, "A2B2"));
  const DecisionContext ctx = appendix_context(g, {}, &live);
  for (const auto& c : ctx.candidates) REQUIRE(c.time_samples.size() == default_time_samples);
  CHECK(ctx.candidates[0].expected_time > ctx.candidates[1].expected_time);
  CHECK(ctx.candidates[0].static_cost < ctx.candidates[1].static_cost);  // the map says path 1
  CHECK(RuleBasedPolicy{}.decide(ctx).chosen == 1);
  const Decision d = BayesianPolicy{}.decide(ctx);
  CHECK(d.chosen == 1);
  CHECK(d.rationale.rejected[0].reason.find("s slower") != std::string::npos);
  MESSAGE(d.rationale.text);
}

TEST_CASE("make_candidate rejects an empty route and edges without a turn between them") {
  const Grid g;
  CHECK_THROWS_WITH_AS(make_candidate(g.net, g.tg, g.model, nullptr, {}, {}),
                       "make_candidate: the route has no edges", InvalidArgument);
  const std::vector<NodeId> gap = {g.tg.node_of(g.net, "A3A2"), g.tg.node_of(g.net, "B1B2")};
  CHECK_THROWS_WITH_AS(make_candidate(g.net, g.tg, g.model, nullptr, gap, {}),
                       "make_candidate: no turn from edge 'A3A2' to edge 'B1B2'", InvalidArgument);
}

TEST_CASE("make_candidate counts every turn's queue, the first turn's too") {
  Grid g;
  std::vector<NodeId> nodes;
  for (const auto& e : appendix_paths[0]) nodes.push_back(g.tg.node_of(g.net, e));
  const double before = make_candidate(g.net, g.tg, g.model, nullptr, nodes, {}).expected_time;
  const ArcId first = g.tg.turn(nodes[0], nodes[1]), second = g.tg.turn(nodes[1], nodes[2]);
  g.model.observe_turn(first, 30.0);
  g.model.observe_turn(second, 50.0);
  // The queue on A3A2 for A2B2, the vehicle's own edge (measured: counting it there halved
  // Hangzhou's time loss), and the one on A2B2 for B2C2.
  CHECK(make_candidate(g.net, g.tg, g.model, nullptr, nodes, {}).expected_time ==
        doctest::Approx(before + 30.0 + 50.0));
  // The same with the signal waits given, as the navigator gives them; the free-flow cost of
  // the Bayesian prior does not move.
  const std::vector<double> signal_waits = {4.0, 7.0};
  CandidateOptions waits;
  waits.signal_waits = signal_waits;
  const Candidate given = make_candidate(g.net, g.tg, g.model, nullptr, nodes, {}, waits);
  const road::Connection& c1 = g.net.connections[g.tg.connection[first]];
  const road::Connection& c2 = g.net.connections[g.tg.connection[second]];
  CHECK(given.expected_time ==
        doctest::Approx(c1.via_time + 4.0 + 30.0 + g.model.edge_time(nodes[1]) + c2.via_time + 7.0 +
                        50.0 + g.model.edge_time(nodes[2])));
  CHECK(given.static_cost ==
        doctest::Approx(
            make_candidate(g.net, g.tg, traffic::TravelTimeModel(g.net, g.tg), nullptr, nodes, {})
                .static_cost));
  // Through the Markov path too: the queue is a delay before the edge it leads into.
  const RealTime live(g);
  traffic::TravelTimeModel queued = live.model;
  queued.observe_turn(second, 50.0);
  const double markov_before =
      make_candidate(g.net, g.tg, live.model, &live.markov, nodes, {}).expected_time;
  CHECK(make_candidate(g.net, g.tg, queued, &live.markov, nodes, {}).expected_time ==
        doctest::Approx(markov_before + 50.0).epsilon(1e-3));
}

TEST_CASE("the appendix cases through the real-time path still choose paths 1, 2 and 3") {
  const Grid g;
  const RealTime live(g);
  Preferences mandatory, emergency;
  mandatory.mandatory = {"A2A1"};
  emergency.mandatory = {"A2A1"};
  emergency.avoid = {"A1B1"};
  const DecisionContext cases[] = {appendix_context(g, {}, &live),
                                   appendix_context(g, mandatory, &live),
                                   appendix_context(g, emergency, &live)};
  for (std::size_t want = 0; want < 3; ++want) {
    const DecisionContext& ctx = cases[want];
    for (const auto& c : ctx.candidates) {
      REQUIRE(c.time_samples.size() == default_time_samples);  // predicted, not free flow
      CHECK(c.variance > 0);
      CHECK(c.expected_time > c.static_cost);  // observed slower than free flow
    }
    CAPTURE(want);
    CHECK(RuleBasedPolicy{}.decide(ctx).chosen == want);
    const Decision d = BayesianPolicy{}.decide(ctx);
    CHECK(d.chosen == want);
    MESSAGE(d.rationale.text);
  }
}

TEST_CASE("appendix case 2: mandatory A2A1 picks path 2") {
  const Grid g;
  Preferences prefs;
  prefs.mandatory = {"A2A1"};
  const DecisionContext ctx = appendix_context(g, prefs);
  for (const Decision& d : {RuleBasedPolicy{}.decide(ctx), BayesianPolicy{}.decide(ctx)}) {
    CAPTURE(d.rationale.policy);
    CHECK(d.chosen == 1);
    CHECK(ranking_text(d.rationale, "expected time") == "123");
    // Path 1 misses the mandatory edge; the counterfactual says so.
    REQUIRE(d.rationale.violations.size() == 1);
    CHECK(d.rationale.violations[0].candidate == 0);
    CHECK(d.rationale.violations[0].kind == "mandatory edge missing");
    CHECK(d.rationale.violations[0].edge == "A2A1");
    CHECK(d.rationale.rejected[0].reason == "misses mandatory edges");
    CHECK(d.rationale.rejected[0].extra_time < 0);  // it was faster
    CHECK(d.rationale.text.find("Mandatory path: A2A1") != std::string::npos);
    MESSAGE(d.rationale.policy << ": " << d.rationale.text);
  }
  // Argmin ignores preferences: it still picks path 1, and its rationale reports the violation.
  CHECK(ArgminPolicy{}.decide(ctx).chosen == 0);
}

TEST_CASE("appendix case 3: emergency with A1B1 forbidden and A2A1 mandatory picks path 3") {
  const Grid g;
  Preferences prefs;
  prefs.mandatory = {"A2A1"};
  prefs.avoid = {"A1B1"};
  const DecisionContext ctx = appendix_context(g, prefs);
  for (const Decision& d : {RuleBasedPolicy{}.decide(ctx), BayesianPolicy{}.decide(ctx)}) {
    CAPTURE(d.rationale.policy);
    CHECK(d.chosen == 2);
    CHECK(d.rationale.text.find("Error edges: A1B1") != std::string::npos);
    CHECK(d.rationale.text.find("Mandatory path: A2A1") != std::string::npos);
    bool forbidden_reported = false;
    for (const auto& v : d.rationale.violations) {
      if (v.candidate == 1 && v.kind == "forbidden edge" && v.edge == "A1B1")
        forbidden_reported = true;
    }
    CHECK(forbidden_reported);
    CHECK(d.rationale.rejected[1].reason == "uses forbidden edge A1B1");
    MESSAGE(d.rationale.policy << ": " << d.rationale.text);
  }
}

TEST_CASE("turn travel times: free flow, smoothing as SUMO's rerouting, signal waits, live waits") {
  const road::RoadNetwork net =
      io::read_sumo_net(dynroute::testing::shared_path(grid_net).string());
  const road::TurnGraph tg = road::build_turn_graph(net);
  traffic::TravelTimeModel model(net, tg, {0.25, 0.1});
  const NodeId a2b2 = tg.node_of(net, "A2B2"), a3a2 = tg.node_of(net, "A3A2");
  ArcId turn = ArcId::invalid();
  for (ArcId a : tg.graph.out_arcs(a3a2)) {
    if (tg.graph.head(a) == a2b2) turn = a;
  }
  REQUIRE(turn.valid());
  const double len = model.length(a2b2), limit = len / model.free_flow_edge_time(a2b2);
  CHECK(model.edge_time(a2b2) == doctest::Approx(len / limit));  // never observed: free flow
  // The turn's signal: A3A2 -> A2B2 at junction A2, r^2 / 2C from the net's program.
  const road::Connection& c = net.connections[tg.connection[turn]];
  REQUIRE(c.traffic_light.valid());
  const road::TrafficLight& tl = net.traffic_lights[c.traffic_light];
  const double red = tl.cycle - tl.green[static_cast<std::size_t>(c.link_index)];
  CHECK(model.signal_wait(turn) == doctest::Approx(red * red / (2 * tl.cycle)));
  CHECK(model(turn) == doctest::Approx(c.via_time + len / limit + model.signal_wait(turn)));
  // First observation replaces free flow; later ones are smoothed with weight 0.25 on the old.
  model.observe(a2b2, {limit / 2, 4, -1});
  CHECK(model.edge_time(a2b2) == doctest::Approx(2 * len / limit));
  model.observe(a2b2, {limit / 4, 6, -1});
  CHECK(model.edge_time(a2b2) == doctest::Approx(0.25 * 2 * len / limit + 0.75 * 4 * len / limit));
  // A measured travel time wins over speed; an empty edge means free flow; a standing queue is
  // finite.
  model.observe(a2b2, {-1, -1, 100.0});
  CHECK(model.edge_time(a2b2) ==
        doctest::Approx(0.25 * (0.5 * len / limit + 3 * len / limit) + 0.75 * 100));
  model.observe(a2b2, {0.0, 12, -1});
  CHECK(std::isfinite(model.edge_time(a2b2)));
  // A live signal wait replaces the expected red wait, and can be cleared again.
  model.set_live_signal_wait(turn, 3.5);
  CHECK(model.signal_wait(turn) == 3.5);
  model.set_live_signal_wait(turn, -1);
  CHECK(model.signal_wait(turn) == doctest::Approx(red * red / (2 * tl.cycle)));
  // A turn queue: the first observation replaces 0, later ones are smoothed; a negative excess
  // (the turn's lanes faster than the edge) and an unknown one count as 0; the metric adds it.
  const double before = model(turn);
  CHECK(model.turn_queue(turn) == 0.0);
  model.observe_turn(turn, 40.0);
  CHECK(model.turn_queue(turn) == doctest::Approx(40.0));
  CHECK(model(turn) == doctest::Approx(before + 40.0));
  model.observe_turn(turn, -10.0);
  CHECK(model.turn_queue(turn) == doctest::Approx(0.25 * 40.0));
  model.observe_turn(turn, std::nullopt);
  CHECK(model.turn_queue(turn) == doctest::Approx(0.25 * 0.25 * 40.0));
  // Kept by turn: neither the other turns out of A3A2 nor the other turns into A2B2 have it.
  for (ArcId a : tg.graph.out_arcs(a3a2)) {
    if (a != turn) CHECK(model.turn_queue(a) == 0.0);
  }
  for (ArcId a : tg.graph.in_arcs(a2b2)) {
    if (a != turn) CHECK(model.turn_queue(a) == 0.0);
  }
  CHECK_THROWS_AS(model.observe_turn(turn, INFINITY), InvalidArgument);
  CHECK_THROWS_WITH_AS(model.observe_turn(turn, std::nan("")),
                       ("TravelTimeModel::observe_turn: arc " + std::to_string(turn.value()) +
                        ": excess NaN is not finite")
                           .c_str(),
                       InvalidArgument);
  CHECK_THROWS_WITH_AS(
      model.observe_turn(ArcId(99999), 1.0),
      "TravelTimeModel::observe_turn: arc 99999 is out of range: the turn graph has 192 arcs",
      InvalidArgument);
  model.reset();
  CHECK(model.turn_queue(turn) == 0.0);
  model.observe_turn(turn, 40.0);  // after reset() the first observation replaces again
  CHECK(model.turn_queue(turn) == doctest::Approx(40.0));
  model.reset();
  CHECK_THROWS_WITH_AS(
      model.observe(NodeId(9999), {}),
      "TravelTimeModel::observe: node 9999 is out of range: the turn graph has 80 nodes",
      InvalidArgument);
  CHECK_THROWS_WITH_AS(traffic::TravelTimeModel(net, tg, {1.0, 0.1}),
                       "TravelTimeModel: adaptation_weight 1.000000 is outside [0, 1)",
                       InvalidArgument);
  // It is a metric: searches run on it.
  static_assert(ArcWeights<traffic::TravelTimeModel>);
  Dijkstra<StaticDigraph, double> d(tg.graph);
  CHECK(d.shortest_path(model, tg.node_of(net, "top1B3"), tg.node_of(net, "D2right2")).has_value());
}

}  // namespace test_decision_nets
