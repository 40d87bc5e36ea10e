// Needs ../shared (the paper's five SUMO networks and Bad Hersfeld); skipped without it, failed
// without it under CI=true. Needs SUMO (apt-get install sumo) and python3 for the last two cases.
//
// 1. The reader's counts equal those of an independent Python script over the same XML.
// 2. Dijkstra, A* (straight-line bound) and bidirectional Dijkstra agree on every net.
// 3. SUMO accepts and drives routes produced by our turn graph between far-apart edges.
// 4. The shared demand files read whole, against a count of their tags, and SUMO's own routes
//    are paths of our turn graph.
#include <doctest/doctest.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

#include "dynroute/dynroute.hpp"
#include "dynroute/io/sumo_net.hpp"
#include "dynroute/io/sumo_routes.hpp"
#include "support/shared_data.hpp"

namespace test_sumo_nets {

using namespace dynroute;
using namespace dynroute::road;
namespace fs = std::filesystem;

namespace {

struct NetCase {
  std::string_view name;
  std::string_view path;  // under shared/
};

constexpr std::array<NetCase, 5> paper_nets = {{
    {"Manhattan", "data/xrouting_manhattan/scenario.net.xml"},
    {"Grid 4x4", "data/resco/grid4x4/grid4x4.net.xml"},
    {"Hangzhou 4x4", "data/hangzhou4x4/hangzhou_4x4_gudang_18041610_1h.net.xml"},
    {"Cologne3", "data/resco/cologne3/cologne3.net.xml"},
    {"Ingolstadt21", "data/resco/ingolstadt21/ingolstadt21.net.xml"},
}};
constexpr NetCase bad_hersfeld = {"Bad Hersfeld",
                                  "data/roadgraphs/sumo_badhersfeld/osm_edited.net.xml.gz"};

struct CommandResult {
  int status = -1;
  std::string output;  // stdout and stderr
};

CommandResult run_command(const std::string& command) {
  CommandResult r;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  REQUIRE_MESSAGE(pipe != nullptr, "cannot run: " << command);
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), pipe) != nullptr) r.output += buf.data();
  const int raw = pclose(pipe);
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return r;
}

std::string quoted(const fs::path& p) { return "'" + p.string() + "'"; }

fs::path scratch_dir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("dynroute-test-" + std::to_string(::getpid())) / name;
  fs::create_directories(dir);
  return dir;
}

std::map<std::string, long long> python_counts(const fs::path& net) {
  const auto r = run_command(
      "python3 " + quoted(fs::path(DYNROUTE_TEST_SCRIPTS) / "sumo_counts.py") + " " + quoted(net));
  REQUIRE_MESSAGE(r.status == 0, r.output);
  std::map<std::string, long long> counts;
  std::istringstream in(r.output);
  std::string key;
  long long value = 0;
  while (in >> key >> value) counts[key] = value;
  return counts;
}

struct Loaded {
  RoadNetwork net;
  TurnGraph tg;
  ArcArray<double> time;
};

Loaded load(const NetCase& c) {
  Loaded l{io::read_sumo_net(dynroute::testing::shared_path(std::string(c.path)).string()), {}, {}};
  l.tg = build_turn_graph(l.net);
  l.time = free_flow_times(l.net, l.tg);
  return l;
}

void compare_counts(const NetCase& c) {
  const std::string name(c.name);
  CAPTURE(name);
  const Loaded l = load(c);
  const auto want = python_counts(dynroute::testing::shared_path(std::string(c.path)));
  CHECK(static_cast<long long>(l.net.junctions.size()) == want.at("junctions"));
  CHECK(static_cast<long long>(l.net.edges.size()) == want.at("edges"));
  CHECK(static_cast<long long>(l.net.lanes.size()) == want.at("lanes"));
  CHECK(static_cast<long long>(l.tg.graph.num_nodes()) == want.at("car_edges"));
  CHECK(static_cast<long long>(l.net.connections.size()) == want.at("connections"));
  CHECK(static_cast<long long>(l.tg.graph.num_arcs()) == want.at("car_turns"));
  CHECK(static_cast<long long>(l.net.traffic_lights.size()) == want.at("traffic_lights"));
  long long signalised = 0;
  for (const Connection& conn : l.net.connections) signalised += conn.traffic_light.valid() ? 1 : 0;
  CHECK(signalised == want.at("signalised_connections"));
  double cycles = 0;
  for (const TrafficLight& t : l.net.traffic_lights) cycles += t.cycle;
  CHECK(std::llround(cycles * 1000) == want.at("cycle_sum_ms"));
  MESSAGE(name << ": " << l.net.junctions.size() << " junctions, " << l.net.edges.size()
               << " edges, " << l.tg.graph.num_nodes() << " car edges, " << l.tg.graph.num_arcs()
               << " car turns, " << l.net.traffic_lights.size() << " traffic lights");
}

// Each turn's lanes against the Python script's: every car turn has the same lane set, and on
// Grid 4x4 the approach top2C3 has one lane per turn (right 0, straight 1, left 2).
void compare_turn_lanes(const NetCase& c) {
  const std::string name(c.name);
  CAPTURE(name);
  const Loaded l = load(c);
  const auto r =
      run_command("python3 " + quoted(fs::path(DYNROUTE_TEST_SCRIPTS) / "sumo_counts.py") +
                  " --turn-lanes " + quoted(dynroute::testing::shared_path(std::string(c.path))));
  REQUIRE_MESSAGE(r.status == 0, r.output);
  std::map<std::pair<std::string, std::string>, std::uint64_t> want;
  std::istringstream in(r.output);
  std::string from, to;
  std::uint64_t mask = 0;
  while (in >> from >> to >> mask) want[{from, to}] = mask;
  const ArcArray<std::uint64_t> lanes = turn_lanes(l.net, l.tg);
  REQUIRE(want.size() == l.tg.graph.num_arcs());
  std::size_t differ = 0;
  for (std::uint32_t i = 0; i < l.tg.graph.num_arcs(); ++i) {
    const ArcId a(i);
    const auto key = std::make_pair(l.tg.sumo_id(l.net, l.tg.graph.tail(a)),
                                    l.tg.sumo_id(l.net, l.tg.graph.head(a)));
    differ += want.at(key) != lanes[a] ? 1 : 0;
  }
  CHECK(differ == 0);
}

// Far-apart reachable pairs: the pair of greatest straight-line distance, then random long ones.
std::vector<std::pair<NodeId, NodeId>> far_pairs(const Loaded& l, std::size_t count) {
  const auto& g = l.tg.graph;
  auto position = [&](NodeId v) {
    const Junction& j = l.net.junctions[l.net.edges[l.tg.edge[v]].to];
    return std::pair{j.x, j.y};
  };
  Dijkstra<StaticDigraph, double> dij(g);
  std::vector<std::tuple<double, NodeId, NodeId>> candidates;
  std::mt19937_64 rng(42);
  std::uniform_int_distribution<std::uint32_t> pick(0,
                                                    static_cast<std::uint32_t>(g.num_nodes() - 1));
  const std::size_t sources = std::min<std::size_t>(g.num_nodes(), 60);
  for (std::size_t i = 0; i < sources; ++i) {
    const NodeId s =
        g.num_nodes() <= 60 ? NodeId(static_cast<std::uint32_t>(i)) : NodeId(pick(rng));
    dij.grow_tree(l.time, s);
    for (NodeId t : dij.touched_nodes()) {
      if (t == s) continue;
      const auto [x0, y0] = position(s);
      const auto [x1, y1] = position(t);
      candidates.emplace_back(std::hypot(x1 - x0, y1 - y0), s, t);
    }
  }
  std::sort(candidates.begin(), candidates.end(),
            [](const auto& a, const auto& b) { return std::get<0>(a) > std::get<0>(b); });
  std::vector<std::pair<NodeId, NodeId>> out;
  for (std::size_t i = 0; i < candidates.size() && out.size() < count;
       i += 1 + candidates.size() / (4 * count)) {
    out.emplace_back(std::get<1>(candidates[i]), std::get<2>(candidates[i]));
  }
  return out;
}

}  // namespace

TEST_CASE("reader counts equal an independent Python count (Manhattan, Grid 4x4 and the others)") {
  for (const NetCase& c : paper_nets) compare_counts(c);
  compare_counts(bad_hersfeld);
}

TEST_CASE("each turn's lanes equal an independent Python reading (the five paper nets)") {
  for (const NetCase& c : paper_nets) compare_turn_lanes(c);
  const Loaded grid = load(paper_nets[1]);
  const ArcArray<std::uint64_t> lanes = turn_lanes(grid.net, grid.tg);
  const NodeId approach = grid.tg.node_of(grid.net, "top2C3");
  const auto lanes_into = [&](const char* to) {
    return lanes[grid.tg.turn(approach, grid.tg.node_of(grid.net, to))];
  };
  CHECK(lanes_into("C3B3") == 1);
  CHECK(lanes_into("C3C2") == 2);
  CHECK(lanes_into("C3D3") == 4);
}

TEST_CASE("Dijkstra, A* and bidirectional Dijkstra agree on the SUMO turn graphs") {
  std::vector<NetCase> nets(paper_nets.begin(), paper_nets.end());
  nets.push_back(bad_hersfeld);
  for (const NetCase& c : nets) {
    const std::string name(c.name);
    CAPTURE(name);
    const Loaded l = load(c);
    const StaticDigraph& g = l.tg.graph;
    const StraightLineHeuristic h(l.net, l.tg, l.time);
    Dijkstra<StaticDigraph, double> dij(g);
    AStar<StaticDigraph, double> astar(g);
    BidirectionalDijkstra<StaticDigraph, double> bidir(g);
    std::mt19937_64 rng(2026);
    std::uniform_int_distribution<std::uint32_t> pick(
        0, static_cast<std::uint32_t>(g.num_nodes() - 1));
    int found = 0;
    std::size_t astar_touched = 0, dijkstra_touched = 0;
    for (int q = 0; q < 300; ++q) {
      const NodeId s(pick(rng)), t(pick(rng));
      const auto p1 = dij.shortest_path(l.time, s, t);
      dijkstra_touched += dij.touched_nodes().size();
      const auto p2 = astar.shortest_path(l.time, h.to(t), s, t);
      astar_touched += astar.touched_count();
      const auto p3 = bidir.shortest_path(l.time, s, t);
      REQUIRE(p1.has_value() == p2.has_value());
      REQUIRE(p1.has_value() == p3.has_value());
      if (!p1) continue;
      ++found;
      CHECK(p2->cost == doctest::Approx(p1->cost).epsilon(1e-9));
      CHECK(p3->cost == doctest::Approx(p1->cost).epsilon(1e-9));
    }
    MESSAGE(name << ": " << found << " of 300 random pairs connected; A* labelled " << astar_touched
                 << " nodes, Dijkstra " << dijkstra_touched);
    CHECK(found > 30);
    CHECK(astar_touched <= dijkstra_touched);
  }
}

TEST_CASE(
    "SUMO accepts and completes turn-graph routes between far-apart edges on the five paper nets") {
  if (std::getenv("SUMO_HOME") == nullptr) setenv("SUMO_HOME", "/usr/share/sumo", 1);
  const auto version = run_command("sumo --version");
  REQUIRE_MESSAGE(version.status == 0,
                  "SUMO is needed for this test (apt-get install sumo): " << version.output);
  for (const NetCase& c : paper_nets) {
    const std::string name(c.name);
    CAPTURE(name);
    const Loaded l = load(c);
    const auto pairs = far_pairs(l, 5);
    REQUIRE(pairs.size() == 5);
    const fs::path dir = scratch_dir(fs::path(std::string(c.path)).stem().string());
    const fs::path routes = dir / "routes.rou.xml";
    const fs::path trips = dir / "tripinfo.xml";
    {
      std::ofstream out(routes);
      out << "<routes>\n";
      Dijkstra<StaticDigraph, double> dij(l.tg.graph);
      for (std::size_t i = 0; i < pairs.size(); ++i) {
        const auto p = dij.shortest_path(l.time, pairs[i].first, pairs[i].second);
        REQUIRE(p);
        out << "  <vehicle id=\"probe" << i << "\" depart=\"" << 10 * i << "\"><route edges=\"";
        for (std::size_t k = 0; k < p->nodes.size(); ++k)
          out << (k ? " " : "") << l.tg.sumo_id(l.net, p->nodes[k]);
        out << "\"/></vehicle>\n";
      }
      out << "</routes>\n";
    }
    const auto r =
        run_command("sumo -n " + quoted(dynroute::testing::shared_path(std::string(c.path))) +
                    " -r " + quoted(routes) + " --tripinfo-output " + quoted(trips) +
                    " --no-step-log true --end 20000 --time-to-teleport -1");
    CHECK_MESSAGE(r.status == 0, r.output);
    CHECK_MESSAGE(r.output.find("Error") == std::string::npos, r.output);
    CHECK_MESSAGE(r.output.find("No connection") == std::string::npos, r.output);
    std::ifstream in(trips);
    const std::string tripinfo((std::istreambuf_iterator<char>(in)),
                               std::istreambuf_iterator<char>());
    for (std::size_t i = 0; i < pairs.size(); ++i) {
      CHECK_MESSAGE(tripinfo.find("id=\"probe" + std::to_string(i) + "\"") != std::string::npos,
                    "vehicle probe" << i << " did not arrive");
    }
    MESSAGE(name << ": SUMO drove " << pairs.size() << " routes to their ends");
  }
  fs::remove_all(fs::temp_directory_path() / ("dynroute-test-" + std::to_string(::getpid())));
}

TEST_CASE("Ingolstadt21, the paper's request OD: 3 alternatives with theta 0.5, each method") {
  const Loaded l = load(paper_nets[4]);
  const NodeId s = l.tg.node_of(l.net, "-30482615#4"), t = l.tg.node_of(l.net, "-315358244");
  const auto lengths = turn_lengths(l.net, l.tg);
  for (auto method :
       {AlternativesMethod::exact_filter, AlternativesMethod::esx, AlternativesMethod::penalty}) {
    const std::string name = to_string(method);
    CAPTURE(name);
    AlternativesOptions o;
    o.method = method;
    o.k = 3;
    o.theta = 0.5;
    const auto alt = alternatives(l.tg.graph, l.time, lengths, s, t, o);
    REQUIRE(alt.paths.size() == 3);
    std::ostringstream report;
    for (std::size_t i = 0; i < 3; ++i) {
      report << "  path " << i << ": " << alt.costs[i] << " s, stretch " << alt.stretch[i]
             << ", similarity";
      for (std::size_t j = 0; j < 3; ++j) {
        if (i != j) CHECK(alt.similarity[i][j] <= 0.5);
        report << " " << alt.similarity[i][j];
      }
      report << "\n";
      CHECK(alt.stretch[i] >= 1.0);
    }
    CHECK(alt.stretch[0] == 1.0);
    MESSAGE("Ingolstadt21 alternatives (" << name << "):\n" << report.str());
  }
}

TEST_CASE("k shortest paths on SUMO turn graphs equal textbook Yen (Ingolstadt21, Bad Hersfeld)") {
  for (const NetCase& c : {paper_nets[4], bad_hersfeld}) {
    const std::string name(c.name);
    CAPTURE(name);
    const Loaded l = load(c);
    std::mt19937_64 rng(8);
    std::uniform_int_distribution<std::uint32_t> pick(
        0, static_cast<std::uint32_t>(l.tg.graph.num_nodes() - 1));
    int compared = 0;
    for (int q = 0; q < 30 && compared < 10; ++q) {
      const NodeId s(pick(rng)), t(pick(rng));
      const auto fast = k_shortest_paths(l.tg.graph, l.time, s, t, 8);
      if (fast.paths.empty()) continue;
      const auto yen = yen_k_shortest_paths(l.tg.graph, l.time, s, t, 8);
      REQUIRE(fast.costs.size() == yen.costs.size());
      for (std::size_t i = 0; i < fast.costs.size(); ++i)
        CHECK(fast.costs[i] == doctest::Approx(yen.costs[i]));
      ++compared;
    }
    CHECK(compared == 10);
  }
}

namespace {

// Occurrences of `tag` (e.g. "<trip ") in the file: a count that does not go through pugixml.
std::size_t count_tags(const std::string& text, const std::string& tag) {
  std::size_t n = 0;
  for (std::size_t at = text.find(tag); at != std::string::npos; at = text.find(tag, at + 1)) ++n;
  return n;
}

}  // namespace

TEST_CASE("the shared demand files read whole, and their routes are paths of the turn graph") {
  struct DemandCase {
    std::string net;
    std::string routes;
  };
  const DemandCase cases[] = {
      {"data/resco/grid4x4/grid4x4.net.xml", "data/resco/grid4x4/grid4x4_1.rou.xml"},
      {"data/resco/cologne3/cologne3.net.xml", "data/resco/cologne3/cologne3.rou.xml"},
      {"data/resco/ingolstadt21/ingolstadt21.net.xml",
       "data/resco/ingolstadt21/ingolstadt21.rou.xml"},
      {"data/hangzhou4x4/hangzhou_4x4_gudang_18041610_1h.net.xml",
       "data/hangzhou4x4/hangzhou_4x4_gudang_18041610_1h.rou.xml"},
  };
  for (const DemandCase& c : cases) {
    CAPTURE(c.routes);
    const RoadNetwork net = io::read_sumo_net(testing::shared_path(c.net).string());
    const TurnGraph tg = build_turn_graph(net);
    const std::string path = testing::shared_path(c.routes).string();
    const std::string text = io::read_file(path);
    const std::vector<io::Demand> demand = io::read_sumo_routes(path, net);
    CHECK(demand.size() == count_tags(text, "<vehicle ") + count_tags(text, "<trip "));
    std::size_t trips = 0, broken = 0;
    for (std::size_t i = 0; i < demand.size(); ++i) {
      const io::Demand& d = demand[i];
      if (i > 0) CHECK(demand[i - 1].depart <= d.depart);
      trips += d.is_trip() ? 1 : 0;
      for (std::size_t e = 0; e + 1 < d.route.size(); ++e) {
        const NodeId u = tg.node[d.route[e]], v = tg.node[d.route[e + 1]];
        bool turn = false;
        if (u.valid() && v.valid()) {
          for (ArcId a : tg.graph.out_arcs(u)) turn = turn || tg.graph.head(a) == v;
        }
        broken += turn ? 0 : 1;
      }
    }
    CHECK(trips == count_tags(text, "<trip "));
    CHECK(broken == 0);  // SUMO's own routes: every step is a turn of ours
    MESSAGE(c.routes << ": " << demand.size() << " vehicles, " << trips << " trips");
  }
}

}  // namespace test_sumo_nets
