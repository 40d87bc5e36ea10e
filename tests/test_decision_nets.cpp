// Needs ../shared (Grid 4x4) and SUMO. The paper's three appendix cases on Grid 4x4, and the Markov
// estimator's predictions against "last value" on a travel-time series recorded here from a SUMO
// run of Grid 4x4.
#include <doctest/doctest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <sys/wait.h>
#include <unistd.h>

#include "dynroute/decision/features.hpp"
#include "dynroute/decision/policy.hpp"
#include "dynroute/dynroute.hpp"
#include "dynroute/io/sumo_net.hpp"
#include "support/shared_data.hpp"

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

DecisionContext appendix_context(const Grid& g, const Preferences& prefs) {
  DecisionContext ctx;
  ctx.vehicle = "veh_42";
  ctx.current_edge = "A3A2";
  const road::Junction& a2 = g.net.junctions[g.net.junction("A2")];
  ctx.next_junction = {a2.id, a2.type, a2.type.rfind("traffic_light", 0) == 0};
  ctx.target_edge = "B2C2";
  ctx.preferences = prefs;
  for (const auto& edges : appendix_paths) {
    std::vector<NodeId> nodes;
    for (const auto& e : edges) nodes.push_back(g.tg.node_of(g.net, e));
    ctx.candidates.push_back(make_candidate(g.net, g.tg, g.model, nullptr, nodes, prefs));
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
      CHECK(d.rationale.scores[0].log_prior > d.rationale.scores[2].log_prior);
    }
    MESSAGE(d.rationale.policy << ": " << d.rationale.text);
  }
  CHECK(g.tg.route(g.net, {g.tg.node_of(g.net, "top1B3")}).front() == "top1B3");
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

TEST_CASE(
    "Markov predictions beat 'last value' on a travel-time series recorded from SUMO (Grid 4x4)") {
  if (std::getenv("SUMO_HOME") == nullptr) setenv("SUMO_HOME", "/usr/share/sumo", 1);
  const fs::path dir =
      fs::temp_directory_path() / ("dynroute-markov-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path add = dir / "edgedata.add.xml", out = dir / "edgedata.xml";
  constexpr int period = 30;
  {
    std::ofstream a(add);
    a << "<additional><edgeData id=\"tt\" period=\"" << period << "\" file=\"" << out.string()
      << "\" excludeEmpty=\"false\"/></additional>\n";
  }
  const std::string cmd =
      "sumo -c '" + dynroute::testing::shared_path("data/resco/grid4x4/grid4x4.sumocfg").string() +
      "' -a '" + add.string() + "' --end 3600 --no-step-log true --no-warnings true > '" +
      (dir / "log.txt").string() + "' 2>&1";
  REQUIRE_MESSAGE(std::system(cmd.c_str()) == 0, "SUMO failed: " << cmd);

  // The recorded series: per interval, per edge, SUMO's travel time and speed.
  const Grid g;
  const std::string xml = io::read_file(out.string());
  struct Sample {
    double traveltime = -1, speed = -1;
  };
  std::vector<std::map<std::uint32_t, Sample>> series;
  {
    std::size_t pos = 0;
    while ((pos = xml.find("<interval", pos)) != std::string::npos) {
      const std::size_t end = xml.find("</interval>", pos);
      series.emplace_back();
      std::size_t e = pos;
      while ((e = xml.find("<edge id=\"", e)) != std::string::npos && e < end) {
        const std::size_t close = xml.find('>', e);
        const std::string tag = xml.substr(e, close - e);
        auto attr = [&](const std::string& name) {
          const std::size_t at = tag.find(" " + name + "=\"");
          if (at == std::string::npos) return std::string();
          const std::size_t from = at + name.size() + 3;
          return tag.substr(from, tag.find('"', from) - from);
        };
        const std::string id = attr("id");
        if (!id.empty() && id[0] != ':' && !attr("traveltime").empty()) {
          series.back()[g.tg.node_of(g.net, id).value()] = {std::stod(attr("traveltime")),
                                                            std::stod(attr("speed"))};
        }
        e = close;
      }
      pos = end;
    }
  }
  fs::remove_all(dir);
  REQUIRE(series.size() >= 100);

  // Online: observe interval i, predict interval i + 1; compare with "last value" (interval i).
  std::vector<double> free_time;
  for (std::uint32_t v = 0; v < g.tg.graph.num_nodes(); ++v)
    free_time.push_back(g.model.free_flow_edge_time(NodeId(v)));
  traffic::MarkovOptions o;
  o.interval = period;
  traffic::MarkovEdgeStates est(free_time, o);
  double err_markov = 0, err_last = 0;
  std::size_t n = 0;
  const std::size_t warmup = 20;  // intervals to learn before scoring (10 minutes)
  for (std::size_t i = 0; i + 1 < series.size(); ++i) {
    for (const auto& [v, s] : series[i]) {
      const double limit = g.model.length(NodeId(v)) / g.model.free_flow_edge_time(NodeId(v));
      est.observe(NodeId(v), traffic::EdgeState{s.speed, limit, 0, 0, s.traveltime});
    }
    if (i < warmup) continue;
    for (const auto& [v, next] : series[i + 1]) {
      const auto now = series[i].find(v);
      if (now == series[i].end()) continue;
      err_markov += std::abs(est.expected_time(NodeId(v), 1).mean - next.traveltime);
      err_last += std::abs(now->second.traveltime - next.traveltime);
      ++n;
    }
  }
  REQUIRE(n > 1000);
  MESSAGE("next-interval travel time over " << n << " (edge, interval) pairs: Markov MAE "
                                            << err_markov / n << " s, last value MAE "
                                            << err_last / n << " s");
  CHECK(err_markov < err_last);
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
